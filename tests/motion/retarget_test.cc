// SPDX-License-Identifier: MIT
// Retargeting round trip: a synthetic source skeleton whose joint frames are rotated by arbitrary
// constants against the target's (so its rest pose is no T-pose), driven by known SMPL poses, is
// calibrated and retargeted back to the same poses within 0.1 deg; for five joint-map schemes
// (all joints mapped: CMU amc2bvh, ACCAD; spine2 interpolated: Bandai, Daz (no toes either);
// DeepMimic's split chest and neck).
#include "bodyfit/motion/retarget.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "bodyfit/core/error.h"
#include "bodyfit/motion/joint_map.h"
#include "testing/synthetic_model.h"

namespace bodyfit {
namespace {

using Pose24 = std::array<Eigen::Quaterniond, kNumJoints>;
constexpr double kDeg = M_PI / 180.0;

RestJoints TargetRest() {
  const BodyModel model = testing::MakeSyntheticModel();
  RestJoints J;
  for (int j = 0; j < kNumJoints; ++j) J[j] = model.j_template.row(j).transpose();
  return J;
}

Eigen::Quaterniond RandomRotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, max_angle);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(u(rng), axis));
}

// Poses the scheme can represent exactly: interpolated chains get equal local rotations, joints
// without a source none.
void ConstrainToScheme(const JointMap& map, Pose24* pose) {
  const auto& p = *pose;
  for (int j = 0; j < kNumJoints; ++j)
    if (map.source[j].empty() && !map.interpolated[j]) (*pose)[j] = Eigen::Quaterniond::Identity();
  if (map.interpolated[kSpine1]) (*pose)[kSpine1] = (*pose)[kSpine2] = p[kSpine3];
  if (map.interpolated[kSpine2]) (*pose)[kSpine2] = p[kSpine3];
  if (map.interpolated[kNeck]) (*pose)[kNeck] = p[kHead];
}

Pose24 RandomPose(std::mt19937& rng, const JointMap& map) {
  std::uniform_real_distribution<double> flex(0, 120 * kDeg);
  Pose24 pose;
  for (int j = 0; j < kNumJoints; ++j) pose[j] = RandomRotation(rng, 35 * kDeg);
  pose[kPelvis] = Eigen::Quaterniond(Eigen::AngleAxisd(2 * M_PI * std::uniform_real_distribution<double>(0, 1)(rng),
                                                       Eigen::Vector3d::UnitY())) *
                  RandomRotation(rng, 60 * kDeg);
  for (int k : {kLeftKnee, kRightKnee}) pose[k] = Eigen::AngleAxisd(flex(rng), Eigen::Vector3d::UnitX());
  pose[kLeftElbow] = Eigen::AngleAxisd(flex(rng), -Eigen::Vector3d::UnitY());
  pose[kRightElbow] = Eigen::AngleAxisd(flex(rng), Eigen::Vector3d::UnitY());
  pose[kLeftHand] = pose[kRightHand] = Eigen::Quaterniond::Identity();
  ConstrainToScheme(map, &pose);
  return pose;
}

// Standing, arms down (shoulders turned 85 deg), facing a random heading.
Pose24 NeutralPose(std::mt19937& rng) {
  Pose24 pose;
  for (auto& q : pose) q = Eigen::Quaterniond::Identity();
  pose[kPelvis] = Eigen::AngleAxisd(2 * M_PI * std::uniform_real_distribution<double>(0, 1)(rng), Eigen::Vector3d::UnitY());
  pose[kLeftShoulder] = Eigen::AngleAxisd(-85 * kDeg, Eigen::Vector3d::UnitZ());
  pose[kRightShoulder] = Eigen::AngleAxisd(85 * kDeg, Eigen::Vector3d::UnitZ());
  return pose;
}

// A source skeleton with the map's joint names: world rotation G_s = G_t * C_j (C_j constant and
// arbitrary; wrists share the elbow's, as "wrists reuse the elbow's offset" assumes), positions
// scaled by 1.3 and shifted. Bone-end joints that drive no SMPL joint sit at the bone's end.
class SyntheticSource {
 public:
  SyntheticSource(const JointMap& map, const RestJoints& rest, std::mt19937& rng) : map_(map), rest_(rest) {
    for (int j = 0; j < kNumJoints; ++j) offset_[j] = RandomRotation(rng, M_PI).toRotationMatrix();
    offset_[kLeftWrist] = offset_[kLeftElbow];
    offset_[kRightWrist] = offset_[kRightElbow];
    const int ends[kNumJoints] = {-1, kLeftKnee, kRightKnee, -1, kLeftAnkle, kRightAnkle, -1, kLeftFoot, kRightFoot,
                                  -1, -1, -1, -1, -1, -1, -1, kLeftElbow, kRightElbow, kLeftWrist, kRightWrist,
                                  -1, -1, -1, -1};
    for (int j = 0; j < kNumJoints; ++j) {
      if (!map.source[j].empty()) Add(map.source[j], j);
      if (!map.bone_end[j].empty()) Add(map.bone_end[j], ends[j]);
    }
  }

  Motion Make(const std::vector<Pose24>& poses) const {
    Motion m;
    m.source = "synthetic";
    for (size_t i = 0; i < joints_.size(); ++i) m.skeleton.Add(names_[i], -1, Eigen::Vector3d::Zero());
    for (size_t f = 0; f < poses.size(); ++f) {
      std::array<Eigen::Matrix3d, kNumJoints> world;
      std::array<Eigen::Vector3d, kNumJoints> pos;
      TargetForwardKinematics(poses[f], rest_, &world, &pos);
      MotionFrame frame;
      for (int j : joints_) {
        frame.world_from_joint.push_back(world[j] * offset_[j]);
        frame.position.push_back(1.3 * pos[j] + Eigen::Vector3d(0.5, 1.0, -2.0));
      }
      m.frames.push_back(frame);
      m.times.push_back(static_cast<double>(f));
    }
    return m;
  }

 private:
  void Add(const std::string& name, int smpl_joint) {
    for (const std::string& n : names_)
      if (n == name) return;
    names_.push_back(name);
    joints_.push_back(smpl_joint);
  }
  JointMap map_;
  RestJoints rest_;
  std::array<Eigen::Matrix3d, kNumJoints> offset_;
  std::vector<std::string> names_;
  std::vector<int> joints_;
};

double AngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) / kDeg;
}

class RetargetRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(RetargetRoundTrip, RecoversKnownPosesWithinATenthOfADegree) {
  const JointMap map = JointMapForScheme(GetParam());
  const RestJoints rest = TargetRest();
  std::mt19937 rng(7);
  const SyntheticSource source(map, rest, rng);
  std::vector<Pose24> poses, neutral;
  for (int i = 0; i < 60; ++i) poses.push_back(RandomPose(rng, map));
  for (int i = 0; i < 4; ++i) neutral.push_back(NeutralPose(rng));
  const Motion motion = source.Make(poses);
  const Motion standing = source.Make(neutral);
  ASSERT_EQ(DetectJointMap(motion.skeleton, "synthetic").scheme, map.scheme);

  RetargetOptions options;
  options.max_neutral_score_deg = 10;  // only the standing frames
  options.neutral_frames_per_clip = 4;
  RetargetCalibrator calibrator(map, rest, options);
  calibrator.AddMotion(motion, "random poses");
  calibrator.AddMotion(standing, "standing");
  const RetargetCalibration cal = calibrator.Finish();
  ASSERT_TRUE(cal.hinges_ok) << cal.Summary();
  ASSERT_TRUE(cal.neutral_ok) << cal.Summary();
  EXPECT_EQ(cal.neutral_frames.size(), 4u) << cal.Summary();
  for (const HingeCalibration& h : cal.hinges) EXPECT_LT(h.planarity_deg, 1e-3);

  const ResolvedJointMap resolved = ResolveJointMap(map, motion.skeleton, "synthetic");
  RetargetChecks checks;
  double worst = 0;
  for (int f = 0; f < motion.num_frames(); ++f) {
    const RetargetedPose back = RetargetFrame(motion.frames[f], resolved, cal);
    for (int j = 0; j < kNumJoints; ++j) worst = std::max(worst, AngleDeg(back.local[j], poses[f][j]));
    checks.Add(motion.frames[f], resolved, back, rest);
  }
  EXPECT_LT(worst, 0.1) << cal.Summary();
  for (int l = 0; l < kNumCheckedLimbs; ++l)
    if (checks.bone_error_deg[l].n > 0) {
      EXPECT_LT(checks.bone_error_deg[l].max, 0.01) << CheckedLimbNames()[l];
    }
  EXPECT_EQ(checks.knee_hyperextended, 0);
  EXPECT_EQ(checks.elbow_hyperextended, 0);
  EXPECT_LT(checks.elbow_off_axis_deg.max, 0.01);  // this target's arms are straight along x
}

INSTANTIATE_TEST_SUITE_P(Schemes, RetargetRoundTrip, ::testing::Values("cmu-amc2bvh", "bandai", "deepmimic", "cmu-daz", "accad"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

TEST(RetargetTest, HingeDecompositionSplitsFlexionAndSwing) {
  double flexion = 0, off = 0;
  HingeDecomposition(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX())), Eigen::Vector3d::UnitX(),
                     &flexion, &off);
  EXPECT_NEAR(flexion, 1.0, 1e-12);
  EXPECT_NEAR(off, 0.0, 1e-7);
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ())) *
                               Eigen::Quaterniond(Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY()));
  HingeDecomposition(q, -Eigen::Vector3d::UnitY(), &flexion, &off);
  EXPECT_NEAR(flexion, 0.5, 1e-12);
  EXPECT_NEAR(off, 0.2, 1e-12);
}

TEST(RetargetTest, WithoutBendingTheHingeIsUndetermined) {
  const JointMap map = JointMapForScheme("cmu-amc2bvh");
  const RestJoints rest = TargetRest();
  std::mt19937 rng(3);
  const SyntheticSource source(map, rest, rng);
  std::vector<Pose24> poses;
  for (int i = 0; i < 10; ++i) poses.push_back(NeutralPose(rng));  // knees and elbows straight
  RetargetCalibrator calibrator(map, rest);
  calibrator.AddMotion(source.Make(poses), "standing only");
  const RetargetCalibration cal = calibrator.Finish();
  EXPECT_FALSE(cal.hinges_ok);
  EXPECT_TRUE(cal.neutral_ok);
  // A donor of the same scheme fills the gap.
  RetargetCalibration donor = cal;
  donor.hinges_ok = true;
  donor.source_from_target[kLeftKnee] = Eigen::Matrix3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  RetargetCalibration patched = cal;
  BorrowCalibration(donor, "donor", &patched);
  EXPECT_TRUE(patched.hinges_ok);
  EXPECT_TRUE(patched.source_from_target[kLeftKnee].isApprox(donor.source_from_target[kLeftKnee]));
  EXPECT_NE(patched.borrowed_from.find("donor"), std::string::npos);
  RetargetCalibration other = cal;
  other.scheme = "bandai";
  EXPECT_THROW(BorrowCalibration(other, "x", &patched), Error);
}

TEST(RetargetTest, RestPoseFallbackNeedsAStandingRestPose) {
  const JointMap map = JointMapForScheme("cmu-amc2bvh");
  const RestJoints rest = TargetRest();
  MotionSkeleton t_pose;  // world-aligned T-pose: the target's own rest joints
  std::map<int, int> index;
  const int ends[kNumJoints] = {-1, kLeftKnee, kRightKnee, -1, kLeftAnkle, kRightAnkle, -1, kLeftFoot, kRightFoot,
                                -1, -1, -1, -1, -1, -1, -1, kLeftElbow, kRightElbow, kLeftWrist, kRightWrist,
                                -1, -1, -1, -1};
  std::vector<std::pair<std::string, int>> joints;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!map.source[j].empty()) joints.emplace_back(map.source[j], j);
    if (!map.bone_end[j].empty() && map.bone_end[j] != map.source[ends[j]]) joints.emplace_back(map.bone_end[j], ends[j]);
  }
  for (const auto& [name, j] : joints) {
    if (t_pose.Find(name) >= 0) continue;
    t_pose.Add(name, -1, rest[j]);  // all children of a root at the origin
  }
  const ResolvedJointMap resolved = ResolveJointMap(map, t_pose, "t-pose");
  EXPECT_TRUE(RestPoseStands(RestFrame(t_pose), resolved, 10.0));
  MotionSkeleton line = t_pose;  // Bandai-like: everything along x
  for (Eigen::Vector3d& o : line.offsets) o = Eigen::Vector3d(o.norm(), 0, 0);
  EXPECT_FALSE(RestPoseStands(RestFrame(line), resolved, 10.0));
}

}  // namespace
}  // namespace bodyfit
