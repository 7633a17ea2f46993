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
  // Geman-McClure scale of this stage's data terms (scaled px); 0 = FitOptions::sigma.
  double sigma = 0.0;
  int max_iterations = 30;
};

enum class FlipMode { kAuto, kAlways, kNever };

// Residual blocks that a caller adds to every stage's problem, on the stage's parameter blocks
// (e.g. the temporal term of a sequence fit, fit/sequence.h). Added before the stage freezes the
// blocks it does not optimise; their energy is reported under name(). Must be safe to call from
// concurrent fits (const, no shared state).
class FitTerms {
 public:
  virtual ~FitTerms() = default;
  virtual std::string name() const = 0;
  virtual void AddResidualBlocks(ceres::Problem* problem, const FitStage& stage, double* global_orient,
                                 double* body_pose, double* betas, double* transl,
                                 std::vector<ceres::ResidualBlockId>* ids) const = 0;
};

// Limb-depth hypotheses (fit/depth_hypotheses.h): every start runs the stages up to the branch
// point (the first `after_stages`, the camera stage counted; the default branches before the last
// stage, where the 2D fit has settled, so that a mirror keeps it); the `branch_starts` lowest
// then try the fitted configuration and each single-part hypothesis (one limb's bones mirrored in
// depth, or with torso_lean the upper body leaning the other way) that moves a joint by more than
// 3 cm, each for `screen_iterations` of the next stage (at most `screen` of them); the parts whose
// mirror lowered the energy are combined into one more candidate; the `refine` lowest run the
// remaining stages; the winner of all is picked by the selection energy (FitOptions::
// selection_prior_scale). Settings measured on the hard benchmark's tune set (README "Fitting").
struct DepthHypothesisOptions {
  bool enabled = true;
  int after_stages = 4;
  bool torso_lean = true;
  int screen = 14;
  int screen_iterations = 3;
  int refine = 2;
  // Of the starts (FitOptions::prior_starts), the ones with the lowest energy at the branch point
  // that branch into hypotheses; the others stop there.
  int branch_starts = 5;
  // Of those, only starts whose energy at the branch point is at most this multiple of the lowest
  // start's branch (0 = no limit): a start far above the others rarely wins after its hypotheses.
  double branch_energy_ratio = 1.6;
  // Put the re-placed joints on their keypoints' rays (else on their current rays).
  bool snap_to_keypoints = false;
  // Two configurations whose joints all lie within this distance (m) are one basin: a start whose
  // configuration at the branch point is one an earlier (lower-energy) start already branched
  // from does not branch again, and a screened candidate that one refined before already reached
  // is not refined again. 0 = off (every start branches and every candidate is refined).
  double same_basin_m = 0.02;
};

class KeypointLifter;  // fit/lifter.h
enum class LifterUse { kStart, kInit };

struct FitOptions {
  // Camera stage, then four annealed stages with falling prior weights (SMPLify's schedule shape:
  // pose 404 -> 404 -> 57.4 -> 4.78 and shape 100 -> 50 -> 10 -> 5 as residual weights; here as
  // energy weights tuned with `fit_bench`, see README "Fitting"; `bodyfit fit --prior-weight S` scales the
  // pose-prior ones).
  std::vector<FitStage> stages = DefaultStages();
  static std::vector<FitStage> DefaultStages();
  // Stages used when refining an external estimate (--init): the last two of `stages` (no
  // camera stage, no strongly regularised early stages).
  std::vector<FitStage> RefineStages() const;

  // Geman-McClure sigma in scaled pixels (100 px at a 1000 px image, as SMPLify).
  double sigma = 100.0;
  // The same when refining an external estimate (--init): the estimate puts the body near the
  // points, so the few far ones are detector mistakes; a tighter kernel lets them go.
  double init_sigma = 15.0;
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
  // Soft anchor to an external initial estimate (--init): on the shape at init_weight, and on each
  // body joint's rotation (the turn between the fitted and the initial rotation) at a weight that
  // rises from init_weight where the keypoints see that rotation to init_unseen_weight where they
  // do not (fit/joint_visibility.h: the points the rotation moves first, by confidence), so that
  // an occluded limb, the wrists and hands stay as the estimate has them. Measured on the
  // refinement benchmark's tune set (README "Refinement benchmark"): detector points 78 -> 43 mm
  // PA-MPJPE-12 from a 78 mm estimate, against 86 mm with one weight of 10 and init_sigma 100.
  double init_weight = 200.0;
  double init_unseen_weight = 3000.0;
  double init_shape_weight = -1.0;  // the shape's anchor weight; < 0: init_weight
  // Linear solver of each Levenberg-Marquardt step: the normal equations with dense Cholesky (85
  // parameters: about 2.5x faster than QR of the tall Jacobian, same results to 0.1 mm on the
  // benchmark) or dense QR (the solver before 2026-12, kept for before/after measurements).
  bool dense_qr = false;
  // Derivatives of the model points: in closed form (Body25Evaluator, AnalyticBody25Points; same
  // values as the Jet pass to rounding) or by one ceres::Jet<double, 85> pass (the derivatives
  // before 2026-12, kept for before/after measurements; models with pose blend shapes always use it).
  bool analytic_jacobian = true;
  // Ceres' function tolerance: a stage stops when an iteration lowers its energy by less than this
  // fraction.
  double function_tolerance = 1e-4;
  // Bound on the solver time of one fit (all stages, both orientations), seconds.
  double max_seconds = 5.0;
  // Also start from this many of the pose prior's typical poses (PosePrior::StartPoses; the GMM's
  // component means): each start is fitted through all stages and the lowest final energy wins,
  // then the front/back test runs from the winner. Costs one fit per start. 4 measured: PA-MPJPE
  // 38.7 -> 22.1 mm on held-out mocap poses with the GMM (README "Fitting"); 0 = one start.
  int prior_starts = 4;
  DepthHypothesisOptions hypotheses;
  // The winner among starts, hypotheses and orientations has the lowest final energy with its
  // pose-prior term scaled by this (1: the plain final energy). Above 1 the choice of basin leans
  // on plausibility more than the last stage's fit to noisy points does.
  double selection_prior_scale = 12.0;
  // When > 0, the scale above is only the cap: the scale used is (e / selection_noise_px)^2,
  // clamped to [1, cap], where e is the smallest mean 2D error (scaled px) of any attempt, so
  // clean points pick by the fit to them and noisy points lean on the prior.
  double selection_noise_px = 3.0;
  // A prior used only to rank the attempts (e.g. Pose-NDF): its energy at this weight is added to
  // the selection energy; nullptr = none.
  std::shared_ptr<const PosePrior> selection_prior;
  double selection_prior_weight = 0.0;
  // Pose prior; nullptr means the L2 prior (`--prior none` is NoPosePrior, fit/pose_prior.h).
  std::shared_ptr<const PosePrior> pose_prior;
  // Keypoint lifter (fit/lifter.h): its estimate of pose and orientation from the keypoints is
  // one more start (lifter_use kStart) or is refined as an external estimate would be (kInit: the
  // --init path, its anchor and stages); nullptr = none. Ignored when FitInput::init is given.
  std::shared_ptr<const KeypointLifter> lifter;
  LifterUse lifter_use = LifterUse::kInit;
  // kInit: the anchor and kernel of the lifter's estimate (as init_weight, init_unseen_weight and
  // init_sigma for an external estimate; tuned on the hard benchmark's tune set, README
  // "Fitting"); when the refined fit's mean 2D error exceeds lifter_fallback_fraction x the
  // larger side of the keypoints' box, the search runs too (the lifter one more start) and the
  // better fit to the points wins (0: always search as well).
  double lifter_init_weight = 200.0;
  double lifter_unseen_weight = 10000.0;
  double lifter_sigma = 50.0;
  double lifter_fallback_fraction = 0.1;
  // The lifter estimates no shape: the weight of its refinement's anchor of the shape to the mean
  // (0: the stages' own shape prior only, as in the search).
  double lifter_shape_weight = 20.0;
  // Accurate points (kInit): the weights above and the stages' prior weights suit detector-like
  // keypoints and hold accurate points off. The refinement runs a second time with every prior
  // term (the pose prior, bending, the shape prior, the seen joints' anchor and the shape anchor;
  // not the unseen joints' anchor) scaled by lifter_accurate_prior_scale, and that fit is kept
  // when the first one's mean 2D error is more than lifter_accurate_ratio times its own and its
  // own is below lifter_accurate_fraction x the larger side of the keypoints' box: with noisy
  // points both fits leave about the noise (ratio 1-2), with accurate ones the first leaves the
  // priors' pull. Tuned on the hard benchmark's tune set (README "Fitting"). Ratio 0: off.
  double lifter_accurate_ratio = 2.5;
  double lifter_accurate_fraction = 0.008;
  double lifter_accurate_prior_scale = 0.1;
  // More terms in every stage (FitTerms); nullptr = none.
  std::shared_ptr<const FitTerms> extra_terms;

  // Throws Error naming the first invalid option.
  void Validate() const;
};

}  // namespace bodyfit
