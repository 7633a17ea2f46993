// SPDX-License-Identifier: MIT
#include "bodyfit/prior/gmm_prior.h"

#include <gtest/gtest.h>

#include <ceres/problem.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "bodyfit/core/error.h"
#include "bodyfit/model/body_params.h"

namespace bodyfit {
namespace {

// Two well-separated clusters in 63-d.
std::vector<double> Samples(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<double> x(size_t(n) * kGmmDims);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < kGmmDims; ++d)
      x[size_t(i) * kGmmDims + d] = (i % 3 == 0 ? 0.8 : -0.3) + (0.05 + 0.1 * (d % 4)) * normal(rng);
  return x;
}

TEST(GmmPosePrior, StartPosesAreTheMeansHeaviestFirst) {
  PoseGmm g;
  g.weights = {0.2, 0.5, 0.3};
  for (int k = 0; k < 3; ++k) {
    g.means.push_back(Eigen::VectorXd::Constant(kGmmDims, 0.1 * (k + 1)));
    g.covariances.push_back(Eigen::MatrixXd::Identity(kGmmDims, kGmmDims));
  }
  const GmmPosePrior prior(g);
  const std::vector<std::vector<double>> starts = prior.StartPoses();
  ASSERT_EQ(starts.size(), 3u);
  const double expected[3] = {0.2, 0.3, 0.1};  // components 1, 2, 0
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(starts[i].size(), size_t(kBodyPoseSize));
    for (int d = 0; d < kGmmDims; ++d) EXPECT_DOUBLE_EQ(starts[i][d], expected[i]);
    for (int d = kGmmDims; d < kBodyPoseSize; ++d) EXPECT_EQ(starts[i][d], 0.0);  // hands at rest
  }
}

TEST(PoseGmm, EmIncreasesTheLikelihood) {
  const std::vector<double> x = Samples(1500, 1);
  GmmFitOptions o;
  o.components = 3;
  o.iterations = 15;
  o.regularization = 1e-6;
  std::vector<double> h;
  const PoseGmm g = FitPoseGmm(1500, x.data(), o, &h);
  ASSERT_GE(h.size(), 2u);
  for (size_t i = 1; i < h.size(); ++i) EXPECT_GE(h[i], h[i - 1] - 1e-6) << i;
  EXPECT_GT(h.back(), h.front() + 1.0);
  EXPECT_NEAR(g.MeanLogLikelihood(1500, x.data()), h.back(), std::abs(h.back() - h[h.size() - 2]) + 1.0);
}

TEST(PoseGmm, FileRoundTripAndPriorResidual) {
  const std::vector<double> x = Samples(600, 2);
  GmmFitOptions o;
  o.components = 2;
  o.iterations = 10;
  PoseGmm g = FitPoseGmm(600, x.data(), o);
  g.provenance_json = R"({"license": "test"})";
  const std::string path = (std::filesystem::temp_directory_path() / "bodyfit_gmm_test.json").string();
  WritePoseGmm(path, g);
  const PoseGmm r = ReadPoseGmm(path);
  std::filesystem::remove(path);
  ASSERT_EQ(r.num_components(), 2);
  EXPECT_NEAR(r.MeanLogLikelihood(600, x.data()), g.MeanLogLikelihood(600, x.data()), 1e-3);

  // Prior energy = weight_scale * w * min_k (Mahalanobis_k + 2 (c_k - c_min)) (+ hands), Jacobian by
  // finite differences.
  GmmPriorOptions po;
  const GmmPosePrior prior(r, po);
  std::array<double, kBodyPoseSize> pose{};
  for (int i = 0; i < kGmmDims; ++i) pose[i] = x[i] + 0.01;
  pose[65] = 0.2;
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> ids;
  prior.AddResidualBlocks(&problem, pose.data(), 2.0, &ids);
  ASSERT_EQ(ids.size(), 1u);
  double cost = 0;
  std::vector<double> grad;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, &grad, nullptr);
  EXPECT_GT(cost, 0.5 * 2.0 * 0.04 - 1e-12);  // at least the hand term
  for (int i : {0, 5, 40, 62, 65}) {
    const double h = 1e-6;
    double cp = 0, cm = 0;
    pose[i] += h;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cp, nullptr, nullptr, nullptr);
    pose[i] -= 2 * h;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cm, nullptr, nullptr, nullptr);
    pose[i] += h;
    EXPECT_NEAR(grad[i], (cp - cm) / (2 * h), 1e-4 * (1 + std::abs(grad[i]))) << i;
  }
}

// Found while writing fuzz/fuzz_gmm and reproduced with it (fuzz/corpus/gmm/crash_*.json; its 240 s run
// had not reached such a short input): json::value() threw nlohmann's type_error,
// not bodyfit::Error, for a document that is not an object or a header field of another type.
TEST(PoseGmm, FuzzRegressionMistypedHeaderIsAnError) {
  const std::string path = (std::filesystem::temp_directory_path() / "bodyfit_gmm_fuzz_test.json").string();
  for (const char* text : {"[1]", "1", "\"bodyfit-pose-gmm\"", R"({"format": 1})",
                           R"({"format": "bodyfit-pose-gmm", "version": "1", "dims": 63})",
                           R"({"format": "bodyfit-pose-gmm", "version": 1, "dims": null})"}) {
    {
      std::ofstream out(path);
      out << text;
    }
    try {
      ReadPoseGmm(path);
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": not a version-1 bodyfit-pose-gmm file"), std::string::npos)
          << e.what();
    }
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace bodyfit
