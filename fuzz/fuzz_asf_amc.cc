// SPDX-License-Identifier: MIT
// ParseAsf + ParseAmc, then forward kinematics of what they accepted (AsfAmcToMotion). The input
// is the ASF text, a line "===", and the AMC text (no such line: all ASF, empty AMC); the AMC part
// is parsed with the skeleton of the ASF part when that parses.
#include "bodyfit/motion/asf_amc.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bodyfit;
  const std::string text = fuzz::Bytes(data, size);
  const size_t split = text.find("\n===\n");
  const std::string asf = text.substr(0, split);
  const std::string amc = split == std::string::npos ? std::string() : text.substr(split + 5);
  fuzz::Expect([&] {
    const AsfSkeleton skeleton = ParseAsf(asf, "fuzz.asf");
    const AmcClip clip = ParseAmc(amc, "fuzz.amc", skeleton);
    AsfAmcToMotion(skeleton, clip, 120.0);
  });
  return 0;
}
