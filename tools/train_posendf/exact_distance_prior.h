// SPDX-License-Identifier: MIT
// The "oracle" pose prior, for diagnosis only (fit_bench --prior exact): the energy is
//   weight_scale * w * d(theta)^2,
// d = the exact distance (paper Eq. 2, train::PoseDistance) from the pose to the nearest of a set
// of training poses, found by brute force at every evaluation. It is what a perfectly trained
// Pose-NDF would output, so a fit with it bounds what sharper Pose-NDF training can buy. Far too
// slow for the application (milliseconds per evaluation); the application never links it.
#pragma once

#include <memory>
#include <vector>

#include "bodyfit/fit/pose_prior.h"

namespace bodyfit {

class ExactDistancePrior : public PosePrior {
 public:
  // `manifold`: canonical training poses (train::kPoseValues floats each, joints 1..21).
  // seen_joint_l2_scale / unseen_joint_l2_scale: as PoseNdfPriorOptions (L2 beside d).
  // vector_residual: d as 63 residuals (per joint sqrt(1/2) x the half-angle x the axis of the
  // rotation to the nearest pose's joint), whose Gauss-Newton curvature has full rank, instead of
  // one residual d (rank 1, as Pose-NDF's f). Same energy.
  ExactDistancePrior(std::shared_ptr<const std::vector<float>> manifold, double weight_scale,
                     double seen_joint_l2_scale, double unseen_joint_l2_scale = 1.0, bool vector_residual = false);
  std::string name() const override { return "exact"; }
  void AddResidualBlocks(ceres::Problem* problem, double* body_pose, double weight,
                         std::vector<ceres::ResidualBlockId>* ids) const override;

 private:
  std::shared_ptr<const std::vector<float>> manifold_;
  bool vector_residual_;
  double weight_scale_, seen_l2_, unseen_l2_;
};

}  // namespace bodyfit
