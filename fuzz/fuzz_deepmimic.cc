// SPDX-License-Identifier: MIT
// ParseDeepMimicCharacter + ParseDeepMimicMotion, then forward kinematics of what they accepted
// (DeepMimicToMotion). The input is the character JSON, a line "===", and the motion JSON (no
// such line: all character, empty motion); the motion is parsed with the character that parsed.
#include "bodyfit/motion/deepmimic.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bodyfit;
  const fuzz::TwoFiles in = fuzz::SplitTwoFiles(data, size);  // character, motion
  fuzz::Expect([&] {
    const DeepMimicCharacter character = ParseDeepMimicCharacter(in.first, "fuzz_character.txt");
    const DeepMimicClip clip = ParseDeepMimicMotion(in.second, "fuzz_motion.txt", character);
    DeepMimicToMotion(character, clip);
  });
  return 0;
}
