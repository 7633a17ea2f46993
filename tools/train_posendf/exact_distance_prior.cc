// SPDX-License-Identifier: MIT
#include "exact_distance_prior.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>

#include <cmath>

#include "bodyfit/core/error.h"
#include "bodyfit/model/body_params.h"
#include "bodyfit/prior/pose_ndf_input.h"
#include "posendf_train.h"

namespace bodyfit {
namespace {

constexpr int kSeen = 3 * train::kJoints;  // axis-angle values of joints 1..21

double ValueOf(double x) { return x; }
template <int N>
double ValueOf(const ceres::Jet<double, N>& x) {
  return x.a;
}

// d(theta; b) = sqrt(sum_i 1/2 phi_i^2), phi_i = 2 atan2(|q_i - s b_i|, |q_i + s b_i|), s = sign(q_i . b_i):
// train::PoseDistance written for any scalar type (Jets for the gradient).
template <typename T>
T DistanceToPose(const T* theta, const float* b) {
  T sum(0.0);
  for (int i = 0; i < train::kJoints; ++i) {
    T q[4];
    ceres::AngleAxisToQuaternion(theta + 3 * i, q);
    const float* bi = b + 4 * i;
    T dot(0.0);
    for (int c = 0; c < 4; ++c) dot += q[c] * double(bi[c]);
    const double s = ValueOf(dot) >= 0 ? 1.0 : -1.0;  // value only, no derivative
    T u2(1e-16), v2(0.0);
    for (int c = 0; c < 4; ++c) {
      const T u = q[c] - s * double(bi[c]), v = q[c] + s * double(bi[c]);
      u2 += u * u;
      v2 += v * v;
    }
    const T phi = 2.0 * atan2(sqrt(u2), sqrt(v2));
    sum += 0.5 * phi * phi;
  }
  return sqrt(sum + 1e-16);
}

// The residual to the pose b, joint i's 3 values (vector form): sqrt(1/2) phi_i u_i, with u_i the
// axis of the relative rotation conj(s b_i) q_i, so |r|^2 = d(theta; b)^2 as the scalar form.
template <typename T>
void VectorResidualToPose(const T* theta, const float* b, T* r) {
  for (int i = 0; i < train::kJoints; ++i) {
    T q[4];
    ceres::AngleAxisToQuaternion(theta + 3 * i, q);
    const float* bi = b + 4 * i;
    T dot(0.0);
    for (int c = 0; c < 4; ++c) dot += q[c] * double(bi[c]);
    const double s = ValueOf(dot) >= 0 ? 1.0 : -1.0;
    const T conj_b[4] = {T(s * bi[0]), T(-s * bi[1]), T(-s * bi[2]), T(-s * bi[3])};
    T rel[4], aa[3];
    ceres::QuaternionProduct(conj_b, q, rel);
    ceres::QuaternionToAngleAxis(rel, aa);  // rotation angle 2 phi_i times the axis
    for (int c = 0; c < 3; ++c) r[3 * i + c] = (0.5 * std::sqrt(0.5)) * aa[c];
  }
}

// Scalar form: one residual sqrt(w) d (rank-1 Gauss-Newton curvature, as Pose-NDF's f).
// Vector form: 63 residuals sqrt(w) r (full rank). Both have the energy w d^2.
template <int kResiduals>
class ExactDistanceCost : public ceres::SizedCostFunction<kResiduals, kBodyPoseSize> {
 public:
  ExactDistanceCost(std::shared_ptr<const std::vector<float>> manifold, double weight)
      : manifold_(std::move(manifold)), sqrt_w_(std::sqrt(weight)) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* theta = parameters[0];
    for (int i = 0; i < kSeen; ++i)
      if (!std::isfinite(theta[i])) return false;
    const BodyQuaternions bq = BodyPoseToQuaternions(theta);
    std::vector<float> query(train::kPoseValues);
    for (int c = 0; c < train::kPoseValues; ++c) query[c] = static_cast<float>(bq[c]);
    train::CanonicalizePose(query.data());
    std::vector<int> nearest;
    train::NearestManifoldDistances(*manifold_, query, 8, nullptr, &nearest);
    const float* b = manifold_->data() + size_t(nearest[0]) * train::kPoseValues;
    using Jet = ceres::Jet<double, kSeen>;
    Jet t[kSeen];
    for (int i = 0; i < kSeen; ++i) t[i] = Jet(theta[i], i);
    Jet r[kResiduals];
    if constexpr (kResiduals == 1)
      r[0] = DistanceToPose(t, b);
    else
      VectorResidualToPose(t, b, r);
    for (int k = 0; k < kResiduals; ++k) {
      residuals[k] = sqrt_w_ * r[k].a;
      if (jacobians != nullptr && jacobians[0] != nullptr)
        for (int i = 0; i < kBodyPoseSize; ++i)
          jacobians[0][k * kBodyPoseSize + i] = i < kSeen ? sqrt_w_ * r[k].v[i] : 0.0;
    }
    return true;
  }

 private:
  std::shared_ptr<const std::vector<float>> manifold_;
  double sqrt_w_;
};

struct JointL2 {
  JointL2(double weight, int offset) : sqrt_w(std::sqrt(weight)), offset(offset) {}
  template <typename T>
  bool operator()(const T* body_pose, T* residuals) const {
    for (int c = 0; c < 3; ++c) residuals[c] = sqrt_w * body_pose[offset + c];
    return true;
  }
  double sqrt_w;
  int offset;
};

}  // namespace

ExactDistancePrior::ExactDistancePrior(std::shared_ptr<const std::vector<float>> manifold, double weight_scale,
                                       double seen_joint_l2_scale, double unseen_joint_l2_scale, bool vector_residual)
    : manifold_(std::move(manifold)),
      vector_residual_(vector_residual),
      weight_scale_(weight_scale),
      seen_l2_(seen_joint_l2_scale),
      unseen_l2_(unseen_joint_l2_scale) {
  BODYFIT_CHECK(manifold_ && !manifold_->empty()) << "ExactDistancePrior: no training poses";
}

void ExactDistancePrior::AddResidualBlocks(ceres::Problem* problem, double* body_pose, double weight,
                                           std::vector<ceres::ResidualBlockId>* ids) const {
  ceres::CostFunction* cost =
      vector_residual_ ? static_cast<ceres::CostFunction*>(new ExactDistanceCost<kSeen>(manifold_, weight_scale_ * weight))
                       : new ExactDistanceCost<1>(manifold_, weight_scale_ * weight);
  ids->push_back(problem->AddResidualBlock(cost, nullptr, body_pose));
  for (int j = 1; j <= kNumBodyJoints; ++j) {
    const double w = weight * (j <= train::kJoints ? seen_l2_ : unseen_l2_);
    if (w <= 0) continue;
    ids->push_back(problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<JointL2, 3, kBodyPoseSize>(new JointL2(w, 3 * (j - 1))), nullptr, body_pose));
  }
}

}  // namespace bodyfit
