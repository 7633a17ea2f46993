// SPDX-License-Identifier: MIT
// Plain L2 pose prior: residual (69) = sqrt(w) * body_pose (radians), energy w |theta_body|^2.
// The fallback pose prior (`--prior none` keeps only the bending term and this at a small weight).
// JointL2PriorCostFunctor: the same for one body joint j (1..23), residual (3) = sqrt(w) theta_j
// (the L2 that other priors put beside themselves, e.g. on joints their network does not see).
// Parameter block: body_pose (69).
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <cmath>

#include "bodyfit/model/body_params.h"

namespace bodyfit {

struct PoseL2PriorCostFunctor {
  explicit PoseL2PriorCostFunctor(double weight) : sqrt_w(std::sqrt(weight)) {}
  template <typename T>
  bool operator()(const T* body_pose, T* residuals) const {
    for (int i = 0; i < kBodyPoseSize; ++i) residuals[i] = sqrt_w * body_pose[i];
    return true;
  }
  static ceres::CostFunction* Create(double weight) {
    return new ceres::AutoDiffCostFunction<PoseL2PriorCostFunctor, kBodyPoseSize, kBodyPoseSize>(
        new PoseL2PriorCostFunctor(weight));
  }
  double sqrt_w;
};

struct JointL2PriorCostFunctor {
  JointL2PriorCostFunctor(double weight, int joint) : sqrt_w(std::sqrt(weight)), offset(3 * (joint - 1)) {}
  template <typename T>
  bool operator()(const T* body_pose, T* residuals) const {
    for (int c = 0; c < 3; ++c) residuals[c] = sqrt_w * body_pose[offset + c];
    return true;
  }
  // `joint`: SMPL joint id 1..23.
  static ceres::CostFunction* Create(double weight, int joint) {
    return new ceres::AutoDiffCostFunction<JointL2PriorCostFunctor, 3, kBodyPoseSize>(
        new JointL2PriorCostFunctor(weight, joint));
  }
  double sqrt_w;
  int offset;
};

}  // namespace bodyfit
