// SPDX-License-Identifier: MIT
// The pose priors offered by name (`bodyfit fit --prior NAME`, `fit_bench --prior NAME`),
// resolved and loaded in one place.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bodyfit/fit/pose_prior.h"

namespace bodyfit {

struct NamedPriorOptions {
  std::string file;           // weights file; empty: the shipped default of that prior
  double weight_scale = 0.0;  // > 0 overrides the prior's weight_scale (tuning)
  // L2 beside f for Pose-NDF (PoseNdfPriorOptions::seen_joint_l2_scale): 1 measured better than a
  // pure distance field in fit_bench on held-out mocap poses (assets/prior/MODEL_CARD.md).
  double posendf_l2 = 1.0;
};

struct NamedPrior {
  std::string name;                       // resolved: "gmm", "gmm-open", "posendf", "posendf-open", "l2" or "none"
  std::shared_ptr<const PosePrior> prior; // nullptr for "l2" (the fit's built-in) and "none"
};

// "auto", "gmm", "gmm-open", "posendf", "posendf-open", "l2", "none".
const std::vector<std::string>& PosePriorNames();

// auto = the best prior measured on held-out mocap poses that is shipped: the GMM (PA-MPJPE 23 mm
// clean / 45 mm with an occluded limb with the fit's default starts, 32 / 58 mm with one start,
// against 85 / 121 mm for our Pose-NDF and 90 / 127 mm for L2), then Pose-NDF, then L2.
// "gmm-open" / "posendf-open": trained without non-commercial data. Throws Error naming a missing
// or broken weights file.
NamedPrior LoadNamedPosePrior(const std::string& name, const NamedPriorOptions& options = {});

}  // namespace bodyfit
