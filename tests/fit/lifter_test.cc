// SPDX-License-Identifier: MIT
// The keypoint lifter: its input and output encodings, the .blf reader against a hand-written
// network, damaged files, and its use in the fit.
#include "bodyfit/fit/lifter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "bodyfit/core/checksum.h"
#include "bodyfit/core/error.h"
#include "bodyfit/fit/fitter.h"
#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/pose_presets.h"
#include "testing/assets.h"

namespace bodyfit {
namespace {

void Put32(std::string* s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// A .blf file of a network with the given weights (in the file's order).
std::string BlfFile(int hidden, int blocks, const std::vector<float>& weights, const std::string& format = "") {
  nlohmann::json h = {{"format", format.empty() ? "bodyfit keypoint lifter" : format},
                      {"version", 1},
                      {"inputs", kLifterInputs},
                      {"hidden", hidden},
                      {"blocks", blocks},
                      {"outputs", kLifterOutputs},
                      {"activation", "relu"},
                      {"license", "test"},
                      {"provenance", "lifter_test"}};
  const std::string text = h.dump();
  std::string payload(weights.size() * 4, '\0');
  std::memcpy(payload.data(), weights.data(), payload.size());
  std::string out = "\x89" "BLF\r\n\x1a\n";
  Put32(&out, 1);
  Put32(&out, static_cast<uint32_t>(text.size()));
  Put32(&out, Crc32(text.data(), text.size()));
  Put32(&out, Crc32(payload.data(), payload.size()));
  return out + text + payload;
}

size_t WeightCount(int hidden, int blocks) {
  const size_t i = kLifterInputs, o = kLifterOutputs, h = hidden;
  return 2 * i + h * i + h + blocks * 2 * (h * h + h) + o * h + o;
}

std::vector<float> RandomWeights(int hidden, int blocks, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 0.3f);
  std::vector<float> w(WeightCount(hidden, blocks));
  for (float& v : w) v = n(rng);
  for (int k = 0; k < kLifterInputs; ++k) w[kLifterInputs + k] = 0.5f + std::abs(w[kLifterInputs + k]);  // std > 0
  return w;
}

TEST(LifterTest, TargetAndOutputEncodeTheSameRotations) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.8);
  BodyParams p;
  for (int k = 0; k < kLifterRotations; ++k)
    for (int e = 0; e < 3; ++e) p.joint_rotation(k)[e] = n(rng);
  const std::array<float, kLifterOutputs> t = LifterTarget(p);
  const BodyParams q = LifterOutputToParams(t.data());
  for (int k = 0; k < kLifterRotations; ++k) {
    const Eigen::Matrix3d a = AngleAxisToMatrix(Eigen::Vector3d(p.joint_rotation(k)[0], p.joint_rotation(k)[1],
                                                                p.joint_rotation(k)[2]));
    const Eigen::Matrix3d b = AngleAxisToMatrix(Eigen::Vector3d(q.joint_rotation(k)[0], q.joint_rotation(k)[1],
                                                                q.joint_rotation(k)[2]));
    EXPECT_LT((a - b).norm(), 1e-5) << "rotation " << k;
  }
  for (int k = kLifterRotations; k < 24; ++k)  // the hands stay at rest
    for (int e = 0; e < 3; ++e) EXPECT_EQ(q.joint_rotation(k)[e], 0.0);
  // A non-orthogonal 6D pair is made orthonormal (Gram-Schmidt), not copied.
  std::array<float, kLifterOutputs> skew = t;
  skew[3] += 0.5f;
  const BodyParams r = LifterOutputToParams(skew.data());
  const Eigen::Vector3d w(r.global_orient[0], r.global_orient[1], r.global_orient[2]);
  EXPECT_LT((AngleAxisToMatrix(w).col(0) - Eigen::Vector3d(t[0], t[1], t[2]).cast<double>()).norm(), 1e-5);
}

TEST(LifterTest, InputSeesRaysNotPixels) {
  Eigen::Matrix<double, 25, 3> kp = Eigen::Matrix<double, 25, 3>::Zero();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(200, 700);
  for (int i = 0; i < 25; ++i) kp.row(i) << u(rng), u(rng), 0.9;
  kp(20, 2) = 0.05;  // below min_confidence
  PinholeCamera cam;
  cam.fx = 900, cam.fy = 880, cam.cx = 480, cam.cy = 350;
  const LifterInput a = MakeLifterInput(kp, cam, 0.1);
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.x[3 * 20], 0.0f);
  EXPECT_EQ(a.x[3 * 20 + 2], 0.0f);
  EXPECT_FLOAT_EQ(a.x[3 * 3 + 2], 0.9f);
  // The same rays from a camera with twice the resolution: the same input.
  PinholeCamera cam2 = cam;
  cam2.fx *= 2, cam2.fy *= 2, cam2.cx *= 2, cam2.cy *= 2;
  Eigen::Matrix<double, 25, 3> kp2 = kp;
  kp2.leftCols<2>() *= 2;
  const LifterInput b = MakeLifterInput(kp2, cam2, 0.1);
  ASSERT_TRUE(b.ok);
  for (int k = 0; k < kLifterInputs; ++k) EXPECT_NEAR(a.x[k], b.x[k], 1e-5) << k;
  // The person moved in the image: the same centred layout, another centre ray.
  Eigen::Matrix<double, 25, 3> kp3 = kp;
  kp3.col(0).array() += 90;
  const LifterInput c = MakeLifterInput(kp3, cam, 0.1);
  for (int k = 0; k < 75; ++k) EXPECT_NEAR(a.x[k], c.x[k], 1e-5) << k;
  EXPECT_NEAR(c.x[75] - a.x[75], 90 / cam.fx, 1e-6);
  // Two torso points are not enough.
  kp(2, 2) = kp(5, 2) = 0;
  EXPECT_FALSE(MakeLifterInput(kp, cam, 0.1).ok);
}

TEST(LifterTest, RunsTheNetworkItsFileDescribes) {
  const int hidden = 7, blocks = 2;
  const std::vector<float> w = RandomWeights(hidden, blocks, 11);
  const KeypointLifter net = KeypointLifter::Parse(BlfFile(hidden, blocks, w), "net.blf");
  EXPECT_EQ(net.hidden(), hidden);
  EXPECT_EQ(net.blocks(), blocks);
  EXPECT_EQ(net.provenance(), "lifter_test");
  std::array<float, kLifterInputs> x;
  std::mt19937 rng(2);
  std::normal_distribution<float> n(0.0f, 1.0f);
  for (float& v : x) v = n(rng);
  // The forward pass written out with loops, in double.
  size_t o = 0;
  std::vector<double> in(kLifterInputs);
  for (int k = 0; k < kLifterInputs; ++k) in[k] = (x[k] - w[k]) / w[kLifterInputs + k];
  o = 2 * kLifterInputs;
  auto linear = [&](const std::vector<double>& v, int out, bool relu) {
    std::vector<double> y(out);
    for (int r = 0; r < out; ++r) {
      double s = 0;
      for (size_t c = 0; c < v.size(); ++c) s += w[o + r * v.size() + c] * v[c];
      y[r] = s;
    }
    o += out * v.size();
    for (int r = 0; r < out; ++r) y[r] += w[o + r];
    o += out;
    if (relu)
      for (double& e : y) e = std::max(0.0, e);
    return y;
  };
  std::vector<double> h = linear(in, hidden, true);
  for (int b = 0; b < blocks; ++b) {
    const std::vector<double> t = linear(h, hidden, true);
    const std::vector<double> u = linear(t, hidden, true);
    for (int k = 0; k < hidden; ++k) h[k] += u[k];
  }
  const std::vector<double> y = linear(h, kLifterOutputs, false);
  ASSERT_EQ(o, w.size());
  const std::array<float, kLifterOutputs> got = net.Run(x);
  for (int k = 0; k < kLifterOutputs; ++k) EXPECT_NEAR(got[k], y[k], 1e-4 * (1 + std::abs(y[k]))) << k;
}

// With mirror_average the estimate of the mirrored keypoints is the mirrored estimate; without,
// in general not (the network is not symmetric by itself).
TEST(LifterTest, TheMirrorAverageMakesTheEstimateMirrorSymmetric) {
  KeypointLifter net = KeypointLifter::Parse(BlfFile(16, 1, RandomWeights(16, 1, 8)), "net.blf");
  Eigen::Matrix<double, 25, 3> kp;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(100, 800);
  for (int i = 0; i < 25; ++i) kp.row(i) << u(rng), u(rng), 0.8;
  PinholeCamera cam;
  cam.fx = cam.fy = 1000, cam.cx = 470, cam.cy = 380;
  const Eigen::Matrix<double, 25, 3> mirrored = MirrorKeypoints(kp, cam);
  EXPECT_EQ(mirrored(2, 1), kp(5, 1));  // right shoulder <- left shoulder
  EXPECT_EQ(mirrored(2, 0), 2 * cam.cx - kp(5, 0));
  auto gap = [&]() {
    BodyParams a, b;
    EXPECT_TRUE(net.Predict(kp, cam, 0.1, &a));
    EXPECT_TRUE(net.Predict(mirrored, cam, 0.1, &b));
    const std::array<float, kLifterOutputs> ta = MirrorOutput(LifterTarget(a)), tb = LifterTarget(b);
    double worst = 0;
    for (int k = 0; k < kLifterOutputs; ++k) worst = std::max(worst, double(std::abs(ta[k] - tb[k])));
    return worst;
  };
  EXPECT_LT(gap(), 1e-5);
  net.mirror_average = false;
  EXPECT_GT(gap(), 1e-2);
  // Mirroring twice gives the original.
  const std::array<float, kLifterOutputs> t = LifterTarget(BodyParams());
  EXPECT_EQ(MirrorOutput(MirrorOutput(t)), t);
  EXPECT_TRUE(MirrorKeypoints(mirrored, cam).isApprox(kp));
}

TEST(LifterTest, DamagedFilesAreRefusedWithTheirName) {
  const std::vector<float> w = RandomWeights(5, 1, 4);
  const std::string good = BlfFile(5, 1, w);
  auto message = [](const std::string& bytes) {
    try {
      KeypointLifter::Parse(bytes, "x.blf");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("PK\x03\x04 not a lifter").find("x.blf: not a bodyfit keypoint lifter"), std::string::npos);
  EXPECT_NE(message(good.substr(0, 20)).find("truncated"), std::string::npos);
  EXPECT_NE(message(good.substr(0, good.size() - 4)).find("payload CRC mismatch"), std::string::npos);
  std::string flipped = good;
  flipped[30] ^= 0x20;
  EXPECT_NE(message(flipped).find("header CRC mismatch"), std::string::npos);
  std::vector<float> short_w(w.begin(), w.end() - 1);
  EXPECT_NE(message(BlfFile(5, 1, short_w)).find("the architecture needs"), std::string::npos);
  std::vector<float> nan_w = w;
  nan_w[100] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(message(BlfFile(5, 1, nan_w)).find("not finite"), std::string::npos);
  EXPECT_NE(message(BlfFile(5, 1, w, "bodyfit-posendf")).find("not a keypoint lifter"), std::string::npos);
  EXPECT_EQ(message(good), "accepted");
}

TEST(LifterTest, BadLifterOptionsAreRefused) {
  FitOptions o;
  o.Validate();
  o.lifter_sigma = 0.0;
  EXPECT_THROW(o.Validate(), Error);
  o = FitOptions();
  o.lifter_fallback_fraction = -1.0;
  EXPECT_THROW(o.Validate(), Error);
  o = FitOptions();
  o.lifter_unseen_weight = std::numeric_limits<double>::infinity();
  EXPECT_THROW(o.Validate(), Error);
  o = FitOptions();
  o.lifter_accurate_prior_scale = 0.0;
  EXPECT_THROW(o.Validate(), Error);
  o = FitOptions();
  o.lifter_accurate_ratio = -0.1;
  EXPECT_THROW(o.Validate(), Error);
}

const BodyModel& Model() {
  static const BodyModel model = LoadBodyModel(BODYFIT_ASSETS_DIR "/body_model/bodyfit_neutral.bfm");
  return model;
}

TEST(LifterTest, TheFitStartsFromTheLifterOrRefinesIt) {
  BodyParams truth;
  PresetPose("arms-down", &truth);
  const Eigen::Vector3d w = RotationMatrixToAngleAxis(AngleAxisToMatrix(Eigen::Vector3d(M_PI, 0, 0)));
  truth.global_orient = {w.x(), w.y(), w.z()};
  truth.transl = {0.0, 0.0, 3.0};
  FitInput input;
  input.camera = PinholeCamera::FromImageSize(1000, 1000);
  std::mt19937_64 rng(1);
  input.keypoints = SyntheticKeypoints(Model(), MakeBody25ModelPoints(Model()), truth, input.camera, {}, &rng);
  FitOptions options;
  options.lifter = std::make_shared<const KeypointLifter>(
      KeypointLifter::Parse(BlfFile(8, 1, RandomWeights(8, 1, 5)), "random.blf"));
  options.hypotheses.enabled = false;
  options.lifter_use = LifterUse::kStart;
  const FitResult a = FitBody(Model(), input, options);
  ASSERT_TRUE(a.ok) << a.message;
  auto count = [&](const std::string& start) {
    return std::count_if(a.attempts.begin(), a.attempts.end(), [&](const FitAttempt& t) { return t.start == start; });
  };
  EXPECT_GE(count("lifter"), 1);
  EXPECT_EQ(count("lifter"), count("rest"));  // one per orientation tried
  // kInit: the estimate refined alone (no search) unless the refined fit is poor.
  options.lifter_use = LifterUse::kInit;
  options.lifter_fallback_fraction = 1e9;
  options.lifter_accurate_ratio = 0.0;  // no second refinement with weaker priors (next test)
  const FitResult b = FitBody(Model(), input, options);
  ASSERT_TRUE(b.ok) << b.message;
  ASSERT_EQ(b.attempts.size(), 1u);
  EXPECT_EQ(b.attempts[0].start, "lifter");
  EXPECT_EQ(b.flip_decision, "lifter estimate refined");
  EXPECT_LT(b.iterations, a.iterations);
  // A fallback fraction of 0 calls every fit poor: the search runs as well, the lifter among its starts.
  options.lifter_fallback_fraction = 0.0;
  const FitResult c = FitBody(Model(), input, options);
  ASSERT_TRUE(c.ok) << c.message;
  EXPECT_NE(c.flip_decision.find("searched"), std::string::npos) << c.flip_decision;
  EXPECT_GT(c.iterations, b.iterations);
  EXPECT_LE(c.mean_error_px, b.mean_error_px + 1e-9);  // the better fit to the points won
}

// Exact points: the refinement with the priors x 0.1 fits them closely and is kept; points with a
// detector's noise (here 12 px on a person about 500 px tall) cannot be fitted that closely, and
// the first refinement stays.
TEST(LifterTest, AccuratePointsAreFittedWithWeakerPriors) {
  BodyParams truth;
  PresetPose("walking", &truth);
  const Eigen::Vector3d w = RotationMatrixToAngleAxis(AngleAxisToMatrix(Eigen::Vector3d(M_PI, 0, 0)) *
                                                      AngleAxisToMatrix(Eigen::Vector3d(0, 0.6, 0)));
  truth.global_orient = {w.x(), w.y(), w.z()};
  truth.transl = {0.0, 0.2, 3.5};
  FitInput input;
  input.camera = PinholeCamera::FromImageSize(1000, 1000);
  const Body25ModelPoints points = MakeBody25ModelPoints(Model());
  std::mt19937_64 rng(3);
  input.keypoints = SyntheticKeypoints(Model(), points, truth, input.camera, {}, &rng);
  FitOptions options;
  options.lifter = testing::ShippedLifter();
  const FitResult exact = FitBody(Model(), input, options);
  ASSERT_TRUE(exact.ok) << exact.message;
  EXPECT_NE(exact.flip_decision.find("accurate points"), std::string::npos) << exact.flip_decision;
  options.lifter_accurate_ratio = 0.0;
  const FitResult held = FitBody(Model(), input, options);
  ASSERT_TRUE(held.ok) << held.message;
  EXPECT_EQ(held.flip_decision, "lifter estimate refined");
  EXPECT_LT(exact.mean_error_px, 0.7 * held.mean_error_px);
  EXPECT_LT(exact.mean_error_px, 1.0);

  options = FitOptions();
  options.lifter = testing::ShippedLifter();
  SyntheticOptions noisy;
  noisy.noise_px = 12.0;
  input.keypoints = SyntheticKeypoints(Model(), points, truth, input.camera, noisy, &rng);
  const FitResult detector = FitBody(Model(), input, options);
  ASSERT_TRUE(detector.ok) << detector.message;
  EXPECT_EQ(detector.flip_decision, "lifter estimate refined");
}

}  // namespace
}  // namespace bodyfit
