// SPDX-License-Identifier: MIT
// The Pose-NDF prior term in "projection" form: a Ceres cost function whose residual points from
// the pose to where Pose-NDF's own projection (pose_projection.h) takes it.
//
// Why: f is one scalar residual, so the Gauss-Newton curvature of w f^2 has rank 1 (only across
// the manifold), and Levenberg-Marquardt cannot descend it well when the data term is ambiguous
// (measured with an exact distance field, assets/prior/MODEL_CARD.md "A perfect Pose-NDF": from
// the same starts, scalar 67 mm PA-MPJPE, this form 26 mm). Here each network joint j gets 3
// residuals
//   r_j = sqrt(w) sqrt(1/2) phi_j u_j,
// where conj(b_j) q_j(theta) is a rotation by 2 phi_j about the axis u_j, b = P(q(theta)) the
// projected pose (ProjectPoses, `projection_steps` steps, held fixed in the Jacobian), so that
// |r|^2 = w d(q, P(q))^2 with d the distance of paper Eq. 2 that the network is trained to output:
// about w f^2, with full-rank curvature. Residuals: 3 per network joint; parameter block
// body_pose (kBodyPoseSize); Jacobian in closed form per joint (Jets), zero for joints the network
// does not see. Evaluate returns false only when the pose is not finite. Thread-safe (the network
// is immutable and shared).
#pragma once

#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <memory>
#include <type_traits>
#include <vector>

#include "bodyfit/prior/pose_ndf.h"

namespace bodyfit {

// The 3 values phi u of the rotation from b (unit quaternion w, x, y, z; either sign) to the
// rotation `angle_axis`: conj(s b) q(angle_axis) = rotation by 2 phi about u, s = sign(q . b), so
// phi = arccos(|q . b|) is paper Eq. 2's per-joint angle. For double or Jets.
template <typename T>
void RotationOffsetFrom(const double* b, const T* angle_axis, T* offset) {
  T q[4];
  ceres::AngleAxisToQuaternion(angle_axis, q);
  T dot = q[0] * b[0] + q[1] * b[1] + q[2] * b[2] + q[3] * b[3];
  double dot_value;
  if constexpr (std::is_same_v<T, double>)
    dot_value = dot;
  else
    dot_value = dot.a;
  const double s = dot_value >= 0 ? 1.0 : -1.0;
  const T conj_b[4] = {T(s * b[0]), T(-s * b[1]), T(-s * b[2]), T(-s * b[3])};
  T rel[4];
  ceres::QuaternionProduct(conj_b, q, rel);
  ceres::QuaternionToAngleAxis(rel, offset);  // 2 phi u
  for (int c = 0; c < 3; ++c) offset[c] *= 0.5;
}

class PoseNdfProjectionCostFunction : public ceres::CostFunction {
 public:
  // `weight` >= 0 is w above; `projection_steps` >= 1.
  PoseNdfProjectionCostFunction(std::shared_ptr<const PoseNdf> net, double weight, int projection_steps,
                                PoseNdfEvalOptions options = {});
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  // The residual and Jacobian (num_residuals() x kBodyPoseSize, row-major; may be null) for a
  // given target `projected` (network input order, input_size() values) instead of P(q(theta)).
  void EvaluateToTarget(const double* body_pose, const double* projected, double* residuals, double* jacobian) const;
  // P(q(theta)): the network input of body_pose, projected (input_size() values).
  std::vector<double> ProjectedTarget(const double* body_pose) const;

 private:
  std::shared_ptr<const PoseNdf> net_;
  double sqrt_weight_;
  int projection_steps_;
  PoseNdfEvalOptions options_;
};

}  // namespace bodyfit
