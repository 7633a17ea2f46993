// SPDX-License-Identifier: MIT
#include "exact_distance_prior.h"

#include <ceres/jet.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>

#include <cmath>

#include "bodyfit/core/error.h"
#include "bodyfit/fit/cost_functions/pose_l2_prior.h"
#include "bodyfit/model/body_params.h"
#include "bodyfit/model/skeleton.h"
#include "bodyfit/prior/pose_ndf_input.h"
#include "bodyfit/prior/pose_projection.h"

namespace bodyfit {
namespace {

constexpr int kSeen = 3 * train::kJoints;  // axis-angle values of joints 1..21
using Options = ExactDistanceOptions;

template <int N>
double ValueOf(const ceres::Jet<double, N>& x) {
  return x.a;
}

// Joint i's rotation q (from theta) relative to b_i: rel = conj(s b_i) q with s = sign(q . b_i),
// so rel_w = |q . b_i| >= 0 and its rotation angle is 2 phi_i, phi_i = arccos(|q . b_i|).
template <typename T>
void RelativeRotation(const T* theta, const float* b, int i, T* rel) {
  T q[4];
  ceres::AngleAxisToQuaternion(theta + 3 * i, q);
  const float* bi = b + 4 * i;
  T dot(0.0);
  for (int c = 0; c < 4; ++c) dot += q[c] * double(bi[c]);
  const double s = ValueOf(dot) >= 0 ? 1.0 : -1.0;  // value only, no derivative
  const T conj_b[4] = {T(s * bi[0]), T(-s * bi[1]), T(-s * bi[2]), T(-s * bi[3])};
  ceres::QuaternionProduct(conj_b, q, rel);
}

// The scalar distance from theta to the pose b (train::PoseDistance / OfficialPoseDistance for
// any scalar type, Jets for the gradient). phi_i = atan2(|rel_xyz|, rel_w), stable near 0.
template <typename T>
T DistanceToPose(const T* theta, const float* b, const Options& o) {
  T sum(0.0);
  for (int i = 0; i < train::kJoints; ++i) {
    T rel[4];
    RelativeRotation(theta, b, i, rel);
    if (o.distance == Options::Distance::kOfficial) {
      sum += 1.0 - rel[0];
    } else {
      const T v = sqrt(rel[1] * rel[1] + rel[2] * rel[2] + rel[3] * rel[3] + 1e-30);
      const T phi = atan2(v, rel[0]);
      sum += 0.5 * o.joint_weights[i] * phi * phi;
    }
  }
  if (o.distance == Options::Distance::kOfficial) return sum / double(train::kJoints);
  return sqrt(sum + 1e-16);
}

// The vector form (Eq. 2): joint i's 3 residuals sqrt(w_i / 2) phi_i u_i, u_i the axis of rel, so
// that |r|^2 = d^2.
template <typename T>
void VectorResidualToPose(const T* theta, const float* b, const Options& o, T* r) {
  for (int i = 0; i < train::kJoints; ++i) {
    T rel[4], aa[3];
    RelativeRotation(theta, b, i, rel);
    ceres::QuaternionToAngleAxis(rel, aa);  // 2 phi_i u_i
    for (int c = 0; c < 3; ++c) r[3 * i + c] = (0.5 * std::sqrt(0.5 * o.joint_weights[i])) * aa[c];
  }
}

// Scalar form: one residual sqrt(w) d. Vector form: 63 residuals sqrt(w) r. Both: energy w d^2.
// The target pose b: the nearest training pose (Eq. 2 with the joint weights; brute force), or
// where Pose-NDF's projection takes the current pose.
template <int kResiduals>
class ExactDistanceCost : public ceres::SizedCostFunction<kResiduals, kBodyPoseSize> {
 public:
  ExactDistanceCost(std::shared_ptr<const std::vector<float>> manifold, std::shared_ptr<const PoseNdf> net,
                    const Options& options, double weight)
      : manifold_(std::move(manifold)), net_(std::move(net)), options_(options), sqrt_w_(std::sqrt(weight)) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* theta = parameters[0];
    for (int i = 0; i < kSeen; ++i)
      if (!std::isfinite(theta[i])) return false;
    const BodyQuaternions bq = BodyPoseToQuaternions(theta);
    std::vector<float> target(train::kPoseValues);
    const float* b = nullptr;
    if (net_ == nullptr) {
      for (int c = 0; c < train::kPoseValues; ++c) target[c] = static_cast<float>(bq[c]);
      train::CanonicalizePose(target.data());
      std::vector<int> nearest;
      train::NearestManifoldDistances(*manifold_, target, 8, options_.joint_weights.data(), &nearest);
      b = manifold_->data() + size_t(nearest[0]) * train::kPoseValues;
    } else {
      std::vector<double> in(net_->input_size());
      NdfInputFromBodyQuaternions(net_->architecture(), bq, in.data());
      ProjectionOptions po;
      po.max_steps = options_.projection_steps;
      ProjectPoses(*net_, 1, in.data(), po);
      BodyQuaternions pq = bq;
      NdfInputToBodyQuaternions(net_->architecture(), in.data(), &pq);
      for (int c = 0; c < train::kPoseValues; ++c) target[c] = static_cast<float>(pq[c]);
      train::CanonicalizePose(target.data());
      b = target.data();
    }
    using Jet = ceres::Jet<double, kSeen>;
    Jet t[kSeen];
    for (int i = 0; i < kSeen; ++i) t[i] = Jet(theta[i], i);
    Jet r[kResiduals];
    if constexpr (kResiduals == 1)
      r[0] = DistanceToPose(t, b, options_);
    else
      VectorResidualToPose(t, b, options_, r);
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
  std::shared_ptr<const PoseNdf> net_;
  Options options_;
  double sqrt_w_;
};

void Validate(const Options& o) {
  BODYFIT_CHECK(o.weight_scale >= 0 && o.seen_joint_l2_scale >= 0 && o.unseen_joint_l2_scale >= 0)
      << "ExactDistancePrior: negative weight";
  BODYFIT_CHECK(!(o.vector_residual && o.distance == Options::Distance::kOfficial))
      << "ExactDistancePrior: the vector residual is defined for Eq. 2 only";
  for (double w : o.joint_weights) BODYFIT_CHECK(w > 0) << "ExactDistancePrior: joint weights must be > 0";
}

}  // namespace

std::array<double, train::kJoints> ExactDistanceOptions::UniformJointWeights() {
  std::array<double, train::kJoints> w;
  w.fill(1.0);
  return w;
}

std::array<double, train::kJoints> ExactDistanceOptions::RootHeavyJointWeights() {
  std::array<int, kNumJoints> moved{};
  for (int j = kNumJoints - 1; j >= 1; --j) {  // parents precede their children
    moved[j] += 1;
    if (kJointParents[j] > 0) moved[kJointParents[j]] += moved[j];
  }
  std::array<double, train::kJoints> w;
  double sum = 0;
  for (int i = 0; i < train::kJoints; ++i) sum += w[i] = moved[i + 1];
  for (double& x : w) x *= train::kJoints / sum;
  return w;
}

ExactDistancePrior::ExactDistancePrior(std::shared_ptr<const std::vector<float>> manifold, ExactDistanceOptions options)
    : manifold_(std::move(manifold)), options_(options) {
  BODYFIT_CHECK(manifold_ && !manifold_->empty()) << "ExactDistancePrior: no training poses";
  Validate(options_);
}

ExactDistancePrior::ExactDistancePrior(std::shared_ptr<const PoseNdf> net, ExactDistanceOptions options)
    : net_(std::move(net)), options_(options) {
  options_.vector_residual = true;
  BODYFIT_CHECK(net_ != nullptr && options_.projection_steps >= 1) << "ExactDistancePrior: no network";
  Validate(options_);
}

void ExactDistancePrior::AddResidualBlocks(ceres::Problem* problem, double* body_pose, double weight,
                                           std::vector<ceres::ResidualBlockId>* ids) const {
  const double w = options_.weight_scale * weight;
  ceres::CostFunction* cost = nullptr;
  if (options_.vector_residual)
    cost = new ExactDistanceCost<kSeen>(manifold_, net_, options_, w);
  else
    cost = new ExactDistanceCost<1>(manifold_, net_, options_, w);
  ids->push_back(problem->AddResidualBlock(cost, nullptr, body_pose));
  for (int j = 1; j <= kNumBodyJoints; ++j) {
    const double wl2 = weight * (j <= train::kJoints ? options_.seen_joint_l2_scale : options_.unseen_joint_l2_scale);
    if (wl2 <= 0) continue;
    ids->push_back(problem->AddResidualBlock(JointL2PriorCostFunctor::Create(wl2, j), nullptr, body_pose));
  }
}

}  // namespace bodyfit
