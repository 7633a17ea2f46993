// SPDX-License-Identifier: MIT
#include "bodyfit/prior/pose_ndf_projection_cost_function.h"

#include <algorithm>
#include <cmath>

#include "bodyfit/core/error.h"
#include "bodyfit/model/body_params.h"
#include "bodyfit/prior/pose_ndf_input.h"
#include "bodyfit/prior/pose_projection.h"

namespace bodyfit {

PoseNdfProjectionCostFunction::PoseNdfProjectionCostFunction(std::shared_ptr<const PoseNdf> net, double weight,
                                                             int projection_steps, PoseNdfEvalOptions options)
    : net_(std::move(net)), sqrt_weight_(std::sqrt(weight)), projection_steps_(projection_steps), options_(options) {
  BODYFIT_CHECK(net_ != nullptr) << "PoseNdfProjectionCostFunction: no network";
  BODYFIT_CHECK(std::isfinite(weight) && weight >= 0) << "PoseNdfProjectionCostFunction: weight must be >= 0";
  BODYFIT_CHECK(projection_steps_ >= 1) << "PoseNdfProjectionCostFunction: projection_steps must be >= 1";
  set_num_residuals(3 * net_->architecture().num_joints());
  mutable_parameter_block_sizes()->push_back(kBodyPoseSize);
}

std::vector<double> PoseNdfProjectionCostFunction::ProjectedTarget(const double* body_pose) const {
  std::vector<double> target(net_->input_size());
  NdfInputFromBodyQuaternions(net_->architecture(), BodyPoseToQuaternions(body_pose), target.data());
  ProjectionOptions po;
  po.max_steps = projection_steps_;
  po.eval = options_;
  ProjectPoses(*net_, 1, target.data(), po);
  return target;
}

void PoseNdfProjectionCostFunction::EvaluateToTarget(const double* body_pose, const double* projected,
                                                     double* residuals, double* jacobian) const {
  const std::vector<int>& joints = net_->architecture().joints;
  const double scale = sqrt_weight_ * std::sqrt(0.5);
  if (jacobian != nullptr) std::fill(jacobian, jacobian + size_t(num_residuals()) * kBodyPoseSize, 0.0);
  for (size_t k = 0; k < joints.size(); ++k) {
    const int offset = 3 * (joints[k] - 1);  // SMPL joint joints[k] in body_pose
    const double* b = projected + 4 * k;
    if (jacobian == nullptr) {
      double r[3];
      RotationOffsetFrom(b, body_pose + offset, r);
      for (int c = 0; c < 3; ++c) residuals[3 * k + c] = scale * r[c];
      continue;
    }
    using Jet = ceres::Jet<double, 3>;
    const Jet t[3] = {Jet(body_pose[offset], 0), Jet(body_pose[offset + 1], 1), Jet(body_pose[offset + 2], 2)};
    Jet r[3];
    RotationOffsetFrom(b, t, r);
    for (int c = 0; c < 3; ++c) {
      residuals[3 * k + c] = scale * r[c].a;
      for (int d = 0; d < 3; ++d) jacobian[(3 * k + c) * kBodyPoseSize + offset + d] = scale * r[c].v[d];
    }
  }
}

bool PoseNdfProjectionCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                             double** jacobians) const {
  const double* body_pose = parameters[0];
  for (int i = 0; i < kBodyPoseSize; ++i)
    if (!std::isfinite(body_pose[i])) return false;
  const std::vector<double> target = ProjectedTarget(body_pose);
  EvaluateToTarget(body_pose, target.data(), residuals, jacobians != nullptr ? jacobians[0] : nullptr);
  return true;
}

}  // namespace bodyfit
