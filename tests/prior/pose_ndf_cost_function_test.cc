// SPDX-License-Identifier: MIT
// The Pose-NDF fit term: axis-angle -> quaternion derivative, the cost function's Jacobian against
// ceres::GradientChecker, the prior's residual blocks, default-file lookup, and a fit with it.
#include "bodyfit/prior/pose_ndf_cost_function.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <random>

#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/fit/fitter.h"
#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/pose_presets.h"
#include "bodyfit/prior/pose_ndf_input.h"
#include "bodyfit/prior/pose_ndf_io.h"
#include "bodyfit/prior/pose_ndf_prior.h"
#include "test_networks.h"

namespace bodyfit {
namespace {

using testing::SmallRandomNet;
using testing::StraightKneeNet;

TEST(AngleAxisToQuaternionTest, ValueMatchesCeresAndJacobianMatchesDifferences) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::array<double, 3>> cases = {{0, 0, 0}, {1e-9, -2e-9, 0}, {1e-3, 2e-3, -1e-3}, {0.005, 0, 0.0086},
                                              {0.3, -0.2, 0.1}, {0, M_PI - 1e-6, 0}, {2.5, 2.5, 0}};
  for (int i = 0; i < 10; ++i) cases.push_back({normal(rng), normal(rng), normal(rng)});
  for (const auto& aa : cases) {
    double q[4], dq[12], q_ceres[4];
    AngleAxisToQuaternionWithJacobian(aa.data(), q, dq);
    ceres::AngleAxisToQuaternion(aa.data(), q_ceres);
    for (int e = 0; e < 4; ++e) EXPECT_NEAR(q[e], q_ceres[e], 1e-14);
    for (int k = 0; k < 3; ++k) {
      std::array<double, 3> p = aa, m = aa;
      const double h = 1e-6;
      p[k] += h;
      m[k] -= h;
      double qp[4], qm[4];
      AngleAxisToQuaternionWithJacobian(p.data(), qp, nullptr);
      AngleAxisToQuaternionWithJacobian(m.data(), qm, nullptr);
      for (int e = 0; e < 4; ++e) EXPECT_NEAR(dq[3 * e + k], (qp[e] - qm[e]) / (2 * h), 1e-9) << e << " " << k;
    }
    // Back to axis-angle: the same rotation.
    double back[3];
    QuaternionToAngleAxisShortest(q, back);
    const Eigen::Matrix3d R0 = AngleAxisToMatrix(Eigen::Vector3d(aa[0], aa[1], aa[2]));
    const Eigen::Matrix3d R1 = AngleAxisToMatrix(Eigen::Vector3d(back[0], back[1], back[2]));
    EXPECT_LT((R0 - R1).norm(), 1e-9);
  }
}

void ExpectJacobianOk(const ceres::CostFunction& cost, std::vector<double> pose, double tol) {
  // The checker uses Ridders' extrapolation; start it at a step inside the smooth region of
  // softplus(beta = 100) and away from ReLU kinks (its default 1e-2 straddles many of both).
  ceres::NumericDiffOptions numeric;
  numeric.relative_step_size = 1e-6;
  numeric.ridders_relative_initial_step_size = 1e-5;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  const double* params[] = {pose.data()};
  EXPECT_TRUE(checker.Probe(params, tol, &results)) << results.error_log;
}

TEST(PoseNdfCostFunctionTest, JacobianPassesTheGradientChecker) {
  std::mt19937 rng(2);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const auto& [act, out] : {std::pair{Activation::Softplus(100, 20), Activation::Softplus(100, 20)},
                                 std::pair{Activation::LeakyRelu(0.01), Activation::Relu()}}) {
    auto net = SmallRandomNet(act, out, 3);
    const PoseNdfCostFunction cost(net, 57.4, {PoseNdfPrecision::kDouble, PoseNdfIsa::kAuto});
    for (double scale : {0.5, 1.5, 1e-3}) {
      std::vector<double> pose(kBodyPoseSize);
      for (double& v : pose) v = scale * normal(rng);
      ExpectJacobianOk(cost, pose, 1e-6);
    }
  }
}

TEST(PoseNdfCostFunctionTest, ResidualIsSqrtWeightTimesDistance) {
  auto net = SmallRandomNet(Activation::Softplus(100, 20), Activation::Softplus(100, 20), 4);
  std::vector<double> pose(kBodyPoseSize, 0.0);
  pose[3] = 0.4;                            // left knee (joint 4)
  pose[3 * 21] = pose[3 * 22 + 1] = 2.0;    // hands: not seen by the network
  const PoseNdfCostFunction cost(net, 9.0, {PoseNdfPrecision::kDouble, PoseNdfIsa::kAuto});
  const double* params[] = {pose.data()};
  double r, J[kBodyPoseSize];
  double* jac[] = {J};
  ASSERT_TRUE(cost.Evaluate(params, &r, jac));
  std::vector<double> q(84);
  const BodyQuaternions bq = BodyPoseToQuaternions(pose.data());
  NdfInputFromBodyQuaternions(net->architecture(), bq, q.data());
  EXPECT_NEAR(r, 3.0 * net->Evaluate(q.data(), nullptr, {PoseNdfPrecision::kDouble}), 1e-14);
  for (int k = 63; k < 69; ++k) EXPECT_EQ(J[k], 0.0);
  // The float path (what a fit uses) is close.
  const PoseNdfCostFunction cost_float(net, 9.0);
  double rf;
  ASSERT_TRUE(cost_float.Evaluate(params, &rf, nullptr));
  EXPECT_NEAR(rf, r, 1e-5 * (1 + std::abs(r)));
  pose[5] = std::nan("");
  EXPECT_FALSE(cost.Evaluate(params, &r, jac));
}

TEST(PoseNdfPriorTest, AddsTheNetworkTermAndL2OnUnseenJoints) {
  auto net = SmallRandomNet(Activation::LeakyRelu(0.01), Activation::Relu(), 5);
  const PoseNdfPrior prior(net, PoseNdfPriorOptions::DistanceForm());
  EXPECT_EQ(prior.name(), "posendf");
  std::vector<double> pose(kBodyPoseSize, 0.1);
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> ids;
  prior.AddResidualBlocks(&problem, pose.data(), 4.0, &ids);
  ASSERT_EQ(ids.size(), 3u);  // network + hands 22 and 23
  double cost = 0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  std::vector<double> q(84);
  NdfInputFromBodyQuaternions(net->architecture(), BodyPoseToQuaternions(pose.data()), q.data());
  const double f = net->Evaluate(q.data(), nullptr, prior.options().eval);  // half weights by default
  EXPECT_NEAR(2 * cost, 16 * 4.0 * f * f + 4.0 * 6 * 0.01, 1e-5 * (1 + 2 * cost));

  PoseNdfPriorOptions no_l2 = PoseNdfPriorOptions::DistanceForm();
  no_l2.unseen_joint_l2_scale = 0;
  ids.clear();
  ceres::Problem problem2;
  PoseNdfPrior(net, no_l2).AddResidualBlocks(&problem2, pose.data(), 4.0, &ids);
  EXPECT_EQ(ids.size(), 1u);
  PoseNdfPriorOptions bad;
  bad.unseen_joint_l2_scale = -1;
  EXPECT_THROW(PoseNdfPrior(net, bad), Error);
  bad = PoseNdfPriorOptions();
  bad.weight_scale = std::nan("");
  EXPECT_THROW(PoseNdfPrior(net, bad), Error);
}

struct FitCase {
  BodyModel model;
  BodyParams truth;
  FitInput input;
};

const FitCase* MakeFitCase() {
  const std::string model_path = BODYFIT_ASSETS_DIR "/body_model/bodyfit_neutral.bfm";
  if (!FileExists(model_path)) return nullptr;
  static FitCase c = [&] {
    FitCase c;
    c.model = LoadBodyModel(model_path);
    PresetPose("walking", &c.truth);  // right knee bent 0.6 rad
    const Eigen::Vector3d w = RotationMatrixToAngleAxis(AngleAxisToMatrix(Eigen::Vector3d(0, 0.35, 0)) *
                                                        AngleAxisToMatrix(Eigen::Vector3d(M_PI, 0, 0)));
    c.truth.global_orient = {w.x(), w.y(), w.z()};
    c.truth.betas = {0.5, -0.3, 0, 0, 0, 0, 0, 0, 0, 0};
    c.truth.transl = {0.1, -0.1, 4.0};
    c.input.camera = PinholeCamera::FromImageSize(1000, 1000);
    c.input.camera.fx = c.input.camera.fy = 1200;
    std::mt19937_64 rng(5);
    c.input.keypoints =
        SyntheticKeypoints(c.model, MakeBody25ModelPoints(c.model), c.truth, c.input.camera, {}, &rng);
    return c;
  }();
  return &c;
}

// The default stages, with `prior` in place of the L2 prior.
FitResult FitWith(const FitCase& c, std::shared_ptr<const PosePrior> prior) {
  FitOptions options;
  options.pose_prior = std::move(prior);
  options.flip = FlipMode::kNever;
  return FitBody(c.model, c.input, options);
}

// The fit with the prior term on converges stage by stage and still explains the 2D points.
TEST(PoseNdfPriorTest, FitWithThePriorConverges) {
  const FitCase* c = MakeFitCase();
  if (c == nullptr) GTEST_SKIP() << "the default body model is not built";
  auto prior = std::make_shared<const PoseNdfPrior>(
      SmallRandomNet(Activation::Softplus(100, 20), Activation::Softplus(100, 20), 7), PoseNdfPriorOptions::DistanceForm());
  const FitResult r = FitWith(*c, prior);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.stages.size(), 6u);  // camera, 1-3, the last in two parts (the depth hypotheses' screen)
  for (const StageReport& s : r.stages) {
    EXPECT_NE(s.termination, "FAILURE") << s.name;
    EXPECT_LE(s.final_energy, s.initial_energy * (1 + 1e-9) + 1e-9) << s.name;
  }
  ASSERT_TRUE(r.energies.count("pose_prior"));
  EXPECT_GT(r.energies.at("pose_prior"), 0.0);
  EXPECT_LT(r.mean_error_px, 1.0);
}

// The L2 prior plus a Pose-NDF prior (a test of the term on top of a well-posed fit).
class L2PlusNdfPrior : public PosePrior {
 public:
  L2PlusNdfPrior(std::shared_ptr<const PoseNdf> net, PoseNdfPriorOptions options) : ndf_(net, options) {}
  std::string name() const override { return "l2+posendf"; }
  void AddResidualBlocks(ceres::Problem* problem, double* body_pose, double weight,
                         std::vector<ceres::ResidualBlockId>* ids) const override {
    l2_.AddResidualBlocks(problem, body_pose, weight, ids);
    ndf_.AddResidualBlocks(problem, body_pose, weight, ids);
  }

 private:
  L2PosePrior l2_;
  PoseNdfPrior ndf_;
};

// x component of the right knee's axis-angle: its bend, the only thing the network penalises.
double KneeBend(const FitResult& r) { return r.params.body_pose[3 * (kRightKnee - 1)]; }

// ... and pulls the pose toward the network's zero set, through the axis-angle chain.
TEST(PoseNdfPriorTest, FitWithAStraightKneePriorStraightensTheKnee) {
  const FitCase* c = MakeFitCase();
  if (c == nullptr) GTEST_SKIP() << "the default body model is not built";
  FitOptions options;
  options.flip = FlipMode::kNever;
  const FitResult l2 = FitBody(c->model, c->input, options);
  PoseNdfPriorOptions strong = PoseNdfPriorOptions::DistanceForm();
  strong.weight_scale = 100;
  strong.unseen_joint_l2_scale = 0;
  options.pose_prior = std::make_shared<const L2PlusNdfPrior>(StraightKneeNet(Activation::Softplus(100, 20)), strong);
  const FitResult with = FitBody(c->model, c->input, options);
  ASSERT_TRUE(l2.ok && with.ok);
  // The network: f(rest) = 0.018 (softplus offsets), f(knee bent 0.6 rad) = sin(0.3).
  std::vector<double> pose(kBodyPoseSize, 0.0), q(84);
  const auto net = StraightKneeNet(Activation::Softplus(100, 20));
  NdfInputFromBodyQuaternions(net->architecture(), BodyPoseToQuaternions(pose.data()), q.data());
  const double f_rest = net->Evaluate(q.data(), nullptr);
  pose[3 * (kRightKnee - 1)] = 0.6;
  NdfInputFromBodyQuaternions(net->architecture(), BodyPoseToQuaternions(pose.data()), q.data());
  EXPECT_NEAR(f_rest, 0.018, 0.002);
  EXPECT_NEAR(net->Evaluate(q.data(), nullptr), std::sin(0.3), 0.002);
  EXPECT_GT(KneeBend(l2), 0.5);                   // the L2 fit keeps most of the 0.6 rad bend
  EXPECT_LT(KneeBend(with), KneeBend(l2) - 0.2);  // the knee prior straightens it
}

}  // namespace
}  // namespace bodyfit
