// SPDX-License-Identifier: MIT
#include "bodyfit/fit/fit_options.h"

#include <cmath>

#include "bodyfit/core/error.h"

namespace bodyfit {

std::vector<FitStage> FitOptions::DefaultStages() {
  std::vector<FitStage> stages;
  FitStage camera;
  camera.name = "camera";
  camera.optimize_pose = camera.optimize_shape = false;
  camera.torso_only = true;
  camera.depth_anchor_weight = 1.6e5;  // relative: 1 % off costs 16
  camera.max_iterations = 30;
  stages.push_back(camera);
  // Annealed stages; pose prior weights fall 404 -> 404 -> 57.4 -> 4.78, shape
  // 100 -> 50 -> 10 -> 5, bending tied to the pose weight, as in SMPLify.
  const double pose_w[4] = {404, 404, 57.4, 4.78};
  const double shape_w[4] = {100, 50, 10, 5};
  const int iters[4] = {20, 20, 20, 40};
  const double kDepthAnchor = 100.0;  // relative: 10 % off the torso depth costs 1
  for (int i = 0; i < 4; ++i) {
    FitStage s;
    s.name = "stage" + std::to_string(i + 1);
    s.pose_prior_weight = pose_w[i];
    s.bending_weight = pose_w[i];
    s.shape_weight = shape_w[i];
    s.max_iterations = iters[i];
    s.depth_anchor_weight = kDepthAnchor;
    // The last stage, where the depth hypotheses are screened and ranked and the 2D fit has
    // settled, with a tighter kernel (30 instead of 100): far points there are detector mistakes
    // more often than an unconverged fit. Hard benchmark report set, 100 cases, per case:
    // detector -7.5 +- 3.7 mm, with an occluded limb -6.1 +- 2.5, clean -3.2 +- 2.1, studio14
    // +0.4 +- 1.5 PA-MPJPE-12 (README "Hard benchmark").
    if (i == 3) s.sigma = 30.0;
    stages.push_back(s);
  }
  return stages;
}

std::vector<FitStage> FitOptions::RefineStages() const {
  if (stages.size() <= 2) return stages;
  return {stages[stages.size() - 2], stages.back()};
}

void FitOptions::Validate() const {
  BODYFIT_CHECK(!stages.empty()) << "fit options: no stages";
  for (const FitStage& s : stages) {
    BODYFIT_CHECK(s.max_iterations >= 0) << "fit options: stage " << s.name << ": negative iterations";
    for (double w : {s.data_weight, s.pose_prior_weight, s.bending_weight, s.shape_weight, s.depth_anchor_weight,
                     s.sigma})
      BODYFIT_CHECK(std::isfinite(w) && w >= 0) << "fit options: stage " << s.name << ": weights must be >= 0";
  }
  BODYFIT_CHECK(sigma > 0 && std::isfinite(sigma)) << "fit options: sigma must be > 0";
  BODYFIT_CHECK(init_sigma > 0 && std::isfinite(init_sigma)) << "fit options: init_sigma must be > 0";
  BODYFIT_CHECK(min_confidence >= 0 && min_confidence <= 1) << "--min-confidence must be in [0, 1]";
  BODYFIT_CHECK(init_weight >= 0 && std::isfinite(init_weight)) << "--init-weight must be >= 0";
  BODYFIT_CHECK(init_unseen_weight >= 0 && std::isfinite(init_unseen_weight)) << "--init-unseen-weight must be >= 0";
  for (const double w : {lifter_init_weight, lifter_unseen_weight, lifter_shape_weight, lifter_fallback_fraction})
    BODYFIT_CHECK(w >= 0 && std::isfinite(w)) << "fit options: the lifter's weights and fallback fraction must be >= 0";
  BODYFIT_CHECK(lifter_accurate_ratio >= 0 && std::isfinite(lifter_accurate_ratio))
      << "fit options: lifter_accurate_ratio must be >= 0";
  BODYFIT_CHECK(lifter_accurate_fraction >= 0 && std::isfinite(lifter_accurate_fraction))
      << "fit options: lifter_accurate_fraction must be >= 0";
  BODYFIT_CHECK(lifter_accurate_prior_scale > 0 && lifter_accurate_prior_scale <= 1)
      << "fit options: lifter_accurate_prior_scale must be in (0, 1]";
  BODYFIT_CHECK(lifter_sigma > 0 && std::isfinite(lifter_sigma)) << "fit options: lifter_sigma must be > 0";
  BODYFIT_CHECK(unseen_ankle_weight >= 0 && std::isfinite(unseen_ankle_weight))
      << "fit options: unseen_ankle_weight must be >= 0";
  BODYFIT_CHECK(selection_prior_scale >= 0 && std::isfinite(selection_prior_scale))
      << "fit options: selection_prior_scale must be >= 0";
  BODYFIT_CHECK(selection_noise_px >= 0 && std::isfinite(selection_noise_px))
      << "fit options: selection_noise_px must be >= 0";
  BODYFIT_CHECK(hypotheses.branch_starts >= 1) << "fit options: hypotheses.branch_starts must be >= 1";
  BODYFIT_CHECK(prior_starts >= 0) << "fit options: prior_starts must be >= 0";
  BODYFIT_CHECK(hypotheses.after_stages >= 1 && hypotheses.screen >= 1 && hypotheses.refine >= 1 &&
                hypotheses.screen_iterations >= 0)
      << "fit options: depth hypotheses need after_stages, screen and refine >= 1";
  BODYFIT_CHECK(max_seconds > 0) << "fit options: max_seconds must be > 0";
  BODYFIT_CHECK(function_tolerance > 0 && function_tolerance < 1) << "fit options: function_tolerance must be in (0, 1)";
  BODYFIT_CHECK(hypotheses.same_basin_m >= 0 && std::isfinite(hypotheses.same_basin_m))
      << "fit options: hypotheses.same_basin_m must be >= 0";
  BODYFIT_CHECK(hypotheses.branch_energy_ratio == 0 || hypotheses.branch_energy_ratio >= 1)
      << "fit options: hypotheses.branch_energy_ratio must be 0 (off) or >= 1";
  BODYFIT_CHECK(min_torso_points >= 2 && min_torso_points <= 4) << "fit options: min_torso_points must be 2..4";
}

}  // namespace bodyfit
