// SPDX-License-Identifier: MIT
// ParseAsf + ParseAmc, then forward kinematics of what they accepted (AsfAmcToMotion). The input
// is the ASF text, a line "===", and the AMC text (no such line: all ASF, empty AMC); the AMC part
// is parsed with the skeleton of the ASF part when that parses.
#include "bodyfit/motion/asf_amc.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bodyfit;
  const fuzz::TwoFiles in = fuzz::SplitTwoFiles(data, size);  // ASF, AMC
  fuzz::Expect([&] {
    const AsfSkeleton skeleton = ParseAsf(in.first, "fuzz.asf");
    const AmcClip clip = ParseAmc(in.second, "fuzz.amc", skeleton);
    AsfAmcToMotion(skeleton, clip, 120.0);
  });
  return 0;
}
