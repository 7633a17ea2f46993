// SPDX-License-Identifier: MIT
// Options of the annealed fit: the stage schedule and the solver limits. Every weight multiplies
// an energy term (energy = sum of squared residuals); data residuals are in "scaled pixels"
// (pixels / (max image side / 1000)), so the numbers below mean the same at any resolution.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bodyfit/fit/pose_prior.h"

namespace bodyfit {

struct FitStage {
  std::string name;
  // Which parameter blocks move in this stage.
  bool optimize_orient = true;
  bool optimize_pose = true;
  bool optimize_shape = true;
  bool optimize_transl = true;
  // Data term on torso points only (shoulders, hips): the camera stage.
  bool torso_only = false;
  double data_weight = 1.0;
  double pose_prior_weight = 0.0;   // weight of the pluggable pose prior
  double bending_weight = 0.0;      // SMPLify elbow/knee term
  double shape_weight = 0.0;        // |beta|^2
  double depth_anchor_weight = 0.0; // ((t_z - z_init) / z_init)^2
  int max_iterations = 30;
};

enum class FlipMode { kAuto, kAlways, kNever };

// Limb-depth hypotheses (fit/depth_hypotheses.h), per start: after the first `after_stages` stages
// (the camera stage counts) the fitted configuration and each single-part hypothesis (one limb's
// bones mirrored in depth, or with torso_lean the upper body leaning the other way) that moves a
// joint by more than 3 cm run `screen_iterations` of the next stage (at most `screen` of them);
// the parts whose mirror lowered the energy are combined into one more candidate; the `refine`
// lowest run the remaining stages, and the lowest final energy wins (with the other starts and
// orientations).
struct DepthHypothesisOptions {
  bool enabled = false;
  int after_stages = 3;
  bool torso_lean = true;
  int screen = 14;
  int screen_iterations = 5;
  int refine = 2;
};

struct FitOptions {
  // Camera stage, then four annealed stages with falling prior weights (SMPLify's schedule shape:
  // pose 404 -> 404 -> 57.4 -> 4.78 and shape 100 -> 50 -> 10 -> 5 as residual weights; here as
  // energy weights tuned on `bodyfit bench`, see README "Fitting").
  std::vector<FitStage> stages = DefaultStages();
  static std::vector<FitStage> DefaultStages();
  // Stages used when refining an external estimate (--init): the last two of `stages` (no
  // camera stage, no strongly regularised early stages).
  std::vector<FitStage> RefineStages() const;

  // Geman-McClure sigma in scaled pixels (100 px at a 1000 px image, as SMPLify).
  double sigma = 100.0;
  // Keypoints with a lower confidence are ignored.
  double min_confidence = 0.1;
  // A person needs at least this many confident torso points (of shoulders and hips) to be fitted.
  int min_torso_points = 3;
  // Front/back test: kAuto fits the 180-degree turned body too when the shoulders are close in
  // 2D (edge-on torso: shoulder distance < flip_shoulder_ratio x shoulder-hip length) or the
  // first fit's mean error exceeds flip_error_fraction x the person's 2D height.
  FlipMode flip = FlipMode::kAuto;
  double flip_shoulder_ratio = 0.45;
  double flip_error_fraction = 0.04;
  // Energy weight of an L2 pull to the neutral pose on each ankle whose foot points (big toe,
  // small toe, heel) are all missing, in every stage that moves the pose; 0 = off.
  double unseen_ankle_weight = 0.0;
  // Weight of the soft anchor to an external initial estimate (--init), on pose and shape.
  double init_weight = 10.0;
  // Bound on the solver time of one fit (all stages, both orientations), seconds.
  double max_seconds = 5.0;
  // Also start from this many of the pose prior's typical poses (PosePrior::StartPoses; the GMM's
  // component means): each start is fitted through all stages and the lowest final energy wins,
  // then the front/back test runs from the winner. Costs one fit per start. 4 measured: PA-MPJPE
  // 38.7 -> 22.1 mm on held-out mocap poses with the GMM (README "Fitting"); 0 = one start.
  int prior_starts = 4;
  DepthHypothesisOptions hypotheses;
  // Pose prior; nullptr means the L2 prior.
  std::shared_ptr<const PosePrior> pose_prior;

  // Sets every stage's pose-prior weight to 0 (`--prior none`: only the bending term remains).
  void DisablePosePrior() {
    for (FitStage& s : stages) s.pose_prior_weight = 0.0;
  }

  // Throws Error naming the first invalid option.
  void Validate() const;
};

}  // namespace bodyfit
