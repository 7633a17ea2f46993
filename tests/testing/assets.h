// SPDX-License-Identifier: MIT
// The source tree's assets/ for tests (BODYFIT_ASSETS_DIR), without the environment.
#pragma once

#include <memory>

#include "bodyfit/core/asset_paths.h"
#include "bodyfit/fit/lifter.h"

namespace bodyfit::testing {

inline AssetPaths SourceAssets() { return AssetPathsIn(BODYFIT_ASSETS_DIR); }

// The shipped keypoint lifter (assets/lifter), read once per test binary.
inline std::shared_ptr<const KeypointLifter> ShippedLifter() {
  static const std::shared_ptr<const KeypointLifter> lifter =
      std::make_shared<const KeypointLifter>(KeypointLifter::Load(SourceAssets().lifter));
  return lifter;
}

}  // namespace bodyfit::testing
