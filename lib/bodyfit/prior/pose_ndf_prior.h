// SPDX-License-Identifier: MIT
// Pose-NDF as the fit's pluggable pose prior (fit/pose_prior.h), and where its weights come from.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bodyfit/fit/pose_prior.h"
#include "bodyfit/prior/pose_ndf.h"

namespace bodyfit {

struct PoseNdfPriorOptions {
  // The defaults are the shipped setting (`--prior posendf`, `posendf-open`), the best measured
  // with fit_bench on held-out mocap poses (assets/prior/MODEL_CARD.md, "Pose-NDF in projection
  // form"): the projection residual at weight_scale 256 with the L2 prior beside it at 0.1.
  // DistanceForm() is the paper's one residual f (this project's first setting).
  //
  // The fit's stage weight w keeps its L2-prior meaning (FitOptions::DefaultStages: 404, 404,
  // 57.4, 4.78, and the refine stages); the Pose-NDF energy is weight_scale * w * f^2. Pose-NDF's
  // distance is half the sum over joints of the geodesic distance between unit quaternions, i.e.
  // about a quarter of the summed joint angle (rad) by which a pose is off the manifold, so
  // 16 w f^2 charges an off-manifold angle what the L2 prior w |theta|^2 charged for the same
  // angle away from rest (DistanceForm's 16); the projection form was tuned at 256.
  double weight_scale = 256.0;
  // Body joints that the network does not see (the hands, SMPL joints 22 and 23, for the released
  // layout) get the L2 prior |theta_j|^2 at this fraction of the stage weight, so they stay
  // determined (the data term barely touches them) as they were under the L2 prior. 0 = none.
  // (Relative to w, not to weight_scale * w.)
  double unseen_joint_l2_scale = 1.0;
  // The L2 prior |theta_j|^2 on the network's joints too, at this fraction of the stage weight
  // (0 = pure Pose-NDF). f is one scalar residual, so its Gauss-Newton curvature has rank 1 (only
  // across the manifold); a little L2 keeps the along-manifold directions determined.
  double seen_joint_l2_scale = 0.1;
  // The form of the f term. kDistance: one residual sqrt(weight_scale w) f (PoseNdfCostFunction).
  // kProjection: 3 residuals per joint towards the pose that `projection_steps` steps of
  // Pose-NDF's projection reach (PoseNdfProjectionCostFunction), about the same energy with
  // full-rank Gauss-Newton curvature.
  enum class Residual { kDistance, kProjection };
  Residual residual = Residual::kProjection;
  int projection_steps = 10;
  // Body poses (kBodyPoseSize values each) that the fit also starts from (PosePrior::StartPoses).
  // `--prior posendf` passes the matching GMM's component means (NamedPriorOptions).
  std::vector<std::vector<double>> start_poses;
  // The network's arithmetic in the fit's terms (one pose per evaluation): binary16 weights
  // (kHalfWeights; kFloat where the CPU lacks F16C). On `fit_bench --suite hard --cases 20
  // --report-set tune --prior posendf` it moved the fits as much as float's own rounding does
  // (float on AVX2 against AVX-512), with 10 % less CPU per evaluation of the shipped network and
  // 40 % at the official size (README "The pose prior: Pose-NDF"). kFloat: the network as stored.
  PoseNdfEvalOptions eval{PoseNdfPrecision::kHalfWeights, PoseNdfIsa::kAuto};

  // The paper's form: one residual f at weight_scale 16, no L2 on the network's joints.
  static PoseNdfPriorOptions DistanceForm() {
    PoseNdfPriorOptions o;
    o.residual = Residual::kDistance;
    o.weight_scale = 16.0;
    o.seen_joint_l2_scale = 0.0;
    return o;
  }

  // Throws Error naming the invalid option.
  void Validate() const;
};

// Energy for a stage weight w: weight_scale * w * f(q(theta))^2 (PoseNdfCostFunction, or about
// that in projection form) + seen_joint_l2_scale * w * sum over the network's joints |theta_j|^2 +
// unseen_joint_l2_scale * w * sum over unseen joints |theta_j|^2. Residual blocks on body_pose only.
class PoseNdfPrior : public PosePrior {
 public:
  explicit PoseNdfPrior(std::shared_ptr<const PoseNdf> net, PoseNdfPriorOptions options = {});
  std::string name() const override { return "posendf"; }
  void AddResidualBlocks(ceres::Problem* problem, double* body_pose, double weight,
                         std::vector<ceres::ResidualBlockId>* ids) const override;
  std::vector<std::vector<double>> StartPoses() const override { return options_.start_poses; }
  const std::shared_ptr<const PoseNdf>& network() const { return net_; }
  const PoseNdfPriorOptions& options() const { return options_; }

 private:
  std::shared_ptr<const PoseNdf> net_;
  PoseNdfPriorOptions options_;
  std::vector<int> unseen_joints_;  // SMPL joint ids in 1..23 not among the network's joints
};

// Reads a .bpn weight file into a prior. Throws Error naming the file.
std::shared_ptr<const PoseNdfPrior> LoadPoseNdfPrior(const std::string& path, const PoseNdfPriorOptions& options = {});

// The shipped weights are AssetPaths::posendf (non-commercial) and AssetPaths::posendf_open
// (without non-commercial data: CC BY-SA 3.0 terms) (core/asset_paths.h).

}  // namespace bodyfit
