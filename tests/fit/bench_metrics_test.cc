// SPDX-License-Identifier: MIT
// The hard benchmark's metrics on hand-made joints: depth flips (and which bones count), torso
// lean of a known rotation, limb-length ratios, PA-MPJPE under a similarity transform.
#include "bodyfit/fit/bench_metrics.h"

#include <gtest/gtest.h>

#include <random>

#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/skeleton.h"

namespace bodyfit {
namespace {

// A body 3 m in front of the camera with every joint at depth 3 (all bones parallel to the image).
Joints24 FlatBody() {
  Joints24 j;
  for (int i = 0; i < 24; ++i) j.row(i) << 0.05 * i - 0.6, 0.03 * ((i * 7) % 24) - 0.4, 3.0;
  return j;
}

int BoneIndex(const char* name) {
  for (int k = 0; k < kNumLimbBones; ++k)
    if (std::string(LimbBones()[k].name) == name) return k;
  return -1;
}

TEST(BenchMetricsTest, LimbBonesAreTheEightLimbSegments) {
  ASSERT_EQ(BoneIndex("L forearm"), 2);
  EXPECT_EQ(LimbBones()[BoneIndex("L forearm")].parent, kLeftElbow);
  EXPECT_EQ(LimbBones()[BoneIndex("L forearm")].child, kLeftWrist);
  EXPECT_EQ(LimbBones()[BoneIndex("R shin")].parent, kRightKnee);
  EXPECT_EQ(LimbBones()[BoneIndex("R shin")].child, kRightAnkle);
  EXPECT_EQ(LimbJointIds().size(), 12u);
}

TEST(BenchMetricsTest, AFlippedForearmCountsAsAFlipAndFlatBonesAreNotCounted) {
  Joints24 truth = FlatBody();
  truth.row(kLeftWrist) = truth.row(kLeftElbow) + Eigen::RowVector3d(0.0, 0.1, 0.25);  // pointing away
  Joints24 fitted = truth;
  fitted.row(kLeftWrist) = truth.row(kLeftElbow) + Eigen::RowVector3d(0.0, 0.1, -0.25);  // towards the camera
  const std::array<int, kNumLimbBones> flips = LimbDepthFlips(fitted, truth);
  for (int k = 0; k < kNumLimbBones; ++k)
    EXPECT_EQ(flips[k], k == BoneIndex("L forearm") ? 1 : -1) << LimbBones()[k].name;
  // The same bone fitted with the right sign is counted, not flipped.
  EXPECT_EQ(LimbDepthFlips(truth, truth)[BoneIndex("L forearm")], 0);
  EXPECT_NEAR(LimbDepthFractions(truth)[BoneIndex("L forearm")], 0.25 / std::hypot(0.1, 0.25), 1e-12);
}

TEST(BenchMetricsTest, ABoneWhoseTrueDepthIsUnderTwentyPercentIsNotCounted) {
  Joints24 truth = FlatBody();
  // R thigh: depth 15 % of its length (not counted), L shin: 25 % (counted); both flipped in the fit.
  const Eigen::RowVector3d thigh(0.0, 0.4 * std::sqrt(1 - 0.15 * 0.15), 0.4 * 0.15);
  const Eigen::RowVector3d shin(0.0, 0.4 * std::sqrt(1 - 0.25 * 0.25), 0.4 * 0.25);
  truth.row(kRightKnee) = truth.row(kRightHip) + thigh;
  truth.row(kLeftAnkle) = truth.row(kLeftKnee) + shin;
  Joints24 fitted = truth;
  fitted.row(kRightKnee) = truth.row(kRightHip) + Eigen::RowVector3d(thigh.x(), thigh.y(), -thigh.z());
  fitted.row(kLeftAnkle) = truth.row(kLeftKnee) + Eigen::RowVector3d(shin.x(), shin.y(), -shin.z());
  const std::array<int, kNumLimbBones> flips = LimbDepthFlips(fitted, truth);
  EXPECT_EQ(flips[BoneIndex("R thigh")], -1);
  EXPECT_EQ(flips[BoneIndex("L shin")], 1);
  // With a 10 % threshold the thigh counts too.
  EXPECT_EQ(LimbDepthFlips(fitted, truth, 0.1)[BoneIndex("R thigh")], 1);
}

TEST(BenchMetricsTest, TorsoLeanErrorOfAKnownRotationIsItsAngle) {
  Joints24 truth = FlatBody();
  truth.row(kPelvis) << 0.0, 0.0, 3.0;
  truth.row(kNeck) << 0.0, -0.5, 3.0;  // upright in the image (y down)
  Joints24 fitted = truth;
  const Eigen::Matrix3d R = AngleAxisToMatrix(Eigen::Vector3d(30.0 * M_PI / 180.0, 0, 0));  // leans in depth
  fitted.row(kNeck) = truth.row(kPelvis) + (R * (truth.row(kNeck) - truth.row(kPelvis)).transpose()).transpose();
  EXPECT_NEAR(TorsoLeanErrorDeg(fitted, truth), 30.0, 1e-9);
  EXPECT_NEAR(TorsoLeanErrorDeg(truth, truth), 0.0, 1e-6);
  // A translated and scaled copy leans the same way: no error.
  const Joints24 moved = (2.0 * truth).rowwise() + Eigen::RowVector3d(1, 2, 3);
  EXPECT_NEAR(TorsoLeanErrorDeg(moved, truth), 0.0, 1e-6);
}

TEST(BenchMetricsTest, LimbLengthRatioIsOneForIdenticalBodiesAndTheScaleForAScaledOne) {
  const Joints24 truth = FlatBody();
  const LimbLengthRatios same = LimbLengthRatio(truth, truth);
  EXPECT_DOUBLE_EQ(same.leg, 1.0);
  EXPECT_DOUBLE_EQ(same.arm, 1.0);
  EXPECT_DOUBLE_EQ(same.mean, 1.0);
  const Joints24 bigger = (1.1 * truth).rowwise() + Eigen::RowVector3d(0.3, 0, 1);
  EXPECT_NEAR(LimbLengthRatio(bigger, truth).leg, 1.1, 1e-12);
  EXPECT_NEAR(LimbLengthRatio(bigger, truth).mean, 1.1, 1e-12);
  Joints24 short_arms = truth;  // left forearm halved: arm ratio below 1, legs unchanged
  short_arms.row(kLeftWrist) = 0.5 * (truth.row(kLeftElbow) + truth.row(kLeftWrist));
  EXPECT_LT(LimbLengthRatio(short_arms, truth).arm, 0.99);
  EXPECT_DOUBLE_EQ(LimbLengthRatio(short_arms, truth).leg, 1.0);
}

TEST(BenchMetricsTest, PaMpjpeOfASimilarityTransformedCopyIsZero) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 0.3);
  Joints24 truth;
  for (int i = 0; i < 24; ++i) truth.row(i) << normal(rng), normal(rng), 3.0 + normal(rng);
  const Eigen::Matrix3d R = AngleAxisToMatrix(Eigen::Vector3d(0.4, -1.1, 0.7));
  const Joints24 copy = ((0.8 * (R * truth.transpose())).colwise() + Eigen::Vector3d(0.5, -0.2, 1.0)).transpose();
  std::vector<int> all(24);
  for (int i = 0; i < 24; ++i) all[i] = i;
  EXPECT_LT(PaMpjpeOver(copy, truth, LimbJointIds()), 1e-9);
  EXPECT_LT(PaMpjpeOver(copy, truth, all), 1e-9);
  EXPECT_GT(Mpjpe(copy, truth), 0.1);  // the copy is not the truth before alignment
  // A non-rigid change is not aligned away; over all joints it equals PaMpjpe.
  Joints24 bent = copy;
  bent.row(kLeftWrist) += Eigen::RowVector3d(0.2, 0, 0);
  EXPECT_GT(PaMpjpeOver(bent, truth, LimbJointIds()), 0.005);
  EXPECT_NEAR(PaMpjpeOver(bent, truth, all), PaMpjpe(bent, truth), 1e-12);
}

}  // namespace
}  // namespace bodyfit
