// SPDX-License-Identifier: MIT
// ParseDeepMimicCharacter + ParseDeepMimicMotion, then forward kinematics of what they accepted
// (DeepMimicToMotion). The input is the character JSON, a line "===", and the motion JSON (no
// such line: all character, empty motion); the motion is parsed with the character that parsed.
#include "bodyfit/motion/deepmimic.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bodyfit;
  const std::string text = fuzz::Bytes(data, size);
  const size_t split = text.find("\n===\n");
  const std::string character_text = text.substr(0, split);
  const std::string motion_text = split == std::string::npos ? std::string() : text.substr(split + 5);
  fuzz::Expect([&] {
    const DeepMimicCharacter character = ParseDeepMimicCharacter(character_text, "fuzz_character.txt");
    const DeepMimicClip clip = ParseDeepMimicMotion(motion_text, "fuzz_motion.txt", character);
    DeepMimicToMotion(character, clip);
  });
  return 0;
}
