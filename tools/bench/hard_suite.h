// SPDX-License-Identifier: MIT
// `fit_bench --suite hard`: a benchmark that fails the way real photos fail. Held-out mocap poses
// (the pose set's test split, divided by take into a tune and a report set), over-represented
// hard poses (lying, kneeling, sitting, a raised knee) and limbs pointing at or away from the
// camera, look-at cameras from the full circle and from above, detector-like keypoints, and
// per-condition metrics: PA-MPJPE over 12 limb joints and 24 joints, limb depth flips, torso lean,
// limb-length ratio, 2D error to the clean points, CPU time. See README "Hard benchmark".
#pragma once

#include <string>
#include <vector>

#include "bodyfit/fit/fit_options.h"
#include "bodyfit/model/body_model.h"

namespace bodyfit {

struct HardSuiteOptions {
  std::string poses_file = "build/pose_sets/pose_set_all.bps";
  std::string report_set = "report";  // "report" or "tune"
  int cases = 150;                    // cases (pose + shape + camera); every condition fits each
  unsigned seed = 1;
  std::vector<std::string> conditions;  // condition slugs; empty: all (HardConditionSlugs())
  std::string json_out;                 // --json: table + one record per fit
  std::string cases_dir;                // --write-cases: keypoints + intrinsics per fitted case
  std::string prior_name;               // for the header line only
  bool verbose = false;
};

// "detector", "detector-occluded", "studio14", "clean", in table order.
const std::vector<std::string>& HardConditionSlugs();

// Takes the fit options as fit_bench built them (prior, starts, stage weights). Prints the tables;
// returns the exit code. Throws Error on unreadable inputs.
int RunHardSuite(const HardSuiteOptions& suite, const BodyModel& model, const FitOptions& options);

}  // namespace bodyfit
