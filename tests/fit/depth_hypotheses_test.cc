// SPDX-License-Identifier: MIT
// Limb-depth hypotheses: a mirrored bone keeps every projection and changes its depth sign; a fit
// started with a knee kicked backwards finds the knee raised towards the camera again.
#include "bodyfit/fit/depth_hypotheses.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "bodyfit/fit/fitter.h"
#include "bodyfit/fit/lifter.h"
#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/lbs.h"
#include "bodyfit/model/pose_presets.h"
#include "testing/assets.h"

namespace bodyfit {
namespace {

const BodyModel& Model() {
  static const BodyModel model = LoadBodyModel(BODYFIT_ASSETS_DIR "/body_model/bodyfit_neutral.bfm");
  return model;
}

PinholeCamera Camera() {
  PinholeCamera camera = PinholeCamera::FromImageSize(1000, 1000);
  camera.fx = camera.fy = 1000;
  return camera;
}

// Facing the camera at 3.5 m, the left knee raised towards it, the right arm reaching towards it.
BodyParams KneeRaisedTowardsTheCamera() {
  BodyParams p;
  const Eigen::Vector3d w = RotationMatrixToAngleAxis(AngleAxisToMatrix(Eigen::Vector3d(0, 0.3, 0)) *
                                                      AngleAxisToMatrix(Eigen::Vector3d(M_PI, 0, 0)));
  p.global_orient = {w.x(), w.y(), w.z()};
  p.joint_rotation(1)[0] = -1.3;  // left hip flexed: thigh forward and up
  p.joint_rotation(4)[0] = 2.0;   // left knee flexed: the shin goes down and back
  p.joint_rotation(17)[1] = 0.9;  // right shoulder: arm forward
  p.joint_rotation(17)[2] = 0.6;
  p.joint_rotation(19)[1] = 0.5;  // right elbow bent
  p.betas = {0.5, -0.3, 0.2, 0, 0, 0, 0, 0, 0, 0};
  p.transl = {0.1, 0.0, 3.5};
  return p;
}

Eigen::Vector2d Pixel(const Eigen::Vector3d& P) {
  const PinholeCamera c = Camera();
  double px[2] = {0.0, 0.0};
  EXPECT_TRUE(Project(c, P.data(), px));
  return {px[0], px[1]};
}

int Side(const PosedBody& b, int parent, int child) {
  return BoneDepthSide(b.joints.row(parent).data(), b.joints.row(child).data());
}

TEST(DepthHypothesesTest, MirroredBonesKeepTheProjectionAndChangeTheirDepthSign) {
  const BodyParams truth = KneeRaisedTowardsTheCamera();
  const PosedBody before = PoseBody(Model(), truth, false);
  int exact = 0;
  for (int limb = 0; limb < 4; ++limb)
    for (unsigned flips = 1; flips <= 3; ++flips) {
      DepthHypothesis h;
      h.limb_flips[limb] = flips;
      const LimbJoints& l = kHypothesisLimbs[limb];
      double miss = -1.0;
      const BodyParams p = ApplyDepthHypothesis(Model(), truth, h, &miss);
      const PosedBody after = PoseBody(Model(), p, false);
      SCOPED_TRACE(h.Name());
      EXPECT_GE(miss, 0.0);
      // The upper bone's child always lands on its ray (the root did not move): it changes side.
      EXPECT_LT((Pixel(after.joints.row(l.middle)) - Pixel(before.joints.row(l.middle))).norm(), 1e-6);
      if (flips & 1) {
        EXPECT_EQ(Side(after, l.root, l.middle), -Side(before, l.root, l.middle));
      }
      // Bone lengths are kept (rotations only), and nothing outside the limb moved in 3D.
      EXPECT_NEAR((after.joints.row(l.middle) - after.joints.row(l.end)).norm(),
                  (before.joints.row(l.middle) - before.joints.row(l.end)).norm(), 1e-9);
      EXPECT_LT((after.joints.row(15) - before.joints.row(15)).norm(), 1e-9);
      // Where the end joint's ray meets the sphere around the moved middle joint, every joint
      // keeps its projection (the hand / foot beyond the end moves with it in depth).
      if (miss > 0.0) {
        EXPECT_GT((Pixel(after.joints.row(l.end)) - Pixel(before.joints.row(l.end))).norm(), 1e-3);
        continue;
      }
      ++exact;
      for (int j = 0; j < kNumJoints; ++j) {
        if (kJointParents[j] == l.end) continue;
        EXPECT_LT((Pixel(after.joints.row(j)) - Pixel(before.joints.row(j))).norm(), 1e-6) << "joint " << j;
      }
      if (flips & 2) {
        EXPECT_EQ(Side(after, l.middle, l.end), -Side(before, l.middle, l.end));
      }
    }
  EXPECT_GE(exact, 6);  // most single-limb mirrors in this pose are exact
}

TEST(DepthHypothesesTest, TheLeanMirrorsTheNeckAboutTheSpineAndKeepsTheArmsOnTheirRays) {
  BodyParams truth = KneeRaisedTowardsTheCamera();
  truth.joint_rotation(3)[0] = 0.5;  // upper body bent forward, towards the camera
  const PosedBody before = PoseBody(Model(), truth, false);
  DepthHypothesis h;
  h.lean_flipped = true;
  double miss = -1.0;
  const PosedBody after = PoseBody(Model(), ApplyDepthHypothesis(Model(), truth, h, &miss), false);
  EXPECT_EQ(Side(after, 3, 12), -Side(before, 3, 12));
  for (int j : {12, 15})
    EXPECT_LT((Pixel(after.joints.row(j)) - Pixel(before.joints.row(j))).norm(), 1e-6) << j;
  // The collar bones are short: the shoulders may not reach their rays again. The arm joints are
  // then off by about the reported miss (at 3.5 m and f = 1000 px, 1 cm is 2.9 px).
  EXPECT_GE(miss, 0.0);
  EXPECT_LT(miss, 0.15);
  for (int j : {16, 17, 18, 19, 20, 21})
    EXPECT_LT((Pixel(after.joints.row(j)) - Pixel(before.joints.row(j))).norm(), 1000.0 * 2 * miss / 3.0 + 1e-6) << j;
  for (int j : {0, 1, 2, 4, 5, 7, 8}) EXPECT_LT((after.joints.row(j) - before.joints.row(j)).norm(), 1e-9) << j;
  EXPECT_GT((after.joints.row(12) - before.joints.row(12)).norm(), 0.1);
}

// With observed rays (FitOptions::hypotheses.snap_to_keypoints), a re-placed joint goes onto the
// given ray, not its current one: from a pose with the shoulder and hip turned differently, the
// mirrored arm and leg land on the truth's rays.
TEST(DepthHypothesesTest, WithObservedRaysTheJointsLandOnThem) {
  const BodyParams truth = KneeRaisedTowardsTheCamera();
  const PosedBody gt = PoseBody(Model(), truth, false);
  JointRays rays;
  for (int j = 0; j < kNumJoints; ++j) rays[j] = gt.joints.row(j).transpose();
  BodyParams off = truth;
  off.joint_rotation(1)[0] += 0.15;   // left hip
  off.joint_rotation(17)[2] += 0.2;   // right shoulder
  for (int limb : {1, 2}) {
    DepthHypothesis h;
    h.limb_flips[limb] = 1;
    double miss = -1.0;
    const PosedBody after = PoseBody(Model(), ApplyDepthHypothesis(Model(), off, h, &miss, &rays), false);
    const LimbJoints& l = kHypothesisLimbs[limb];
    SCOPED_TRACE(h.Name());
    EXPECT_LT((Pixel(after.joints.row(l.middle)) - Pixel(gt.joints.row(l.middle))).norm(), 1e-6);
    if (miss == 0.0) {
      EXPECT_LT((Pixel(after.joints.row(l.end)) - Pixel(gt.joints.row(l.end))).norm(), 1e-6);
    }
    // Without the rays the middle joint stays on its own (the perturbed pose's) ray.
    const PosedBody plain = PoseBody(Model(), ApplyDepthHypothesis(Model(), off, h), false);
    EXPECT_GT((Pixel(plain.joints.row(l.middle)) - Pixel(gt.joints.row(l.middle))).norm(), 1.0);
  }
}

TEST(DepthHypothesesTest, SingleHypothesesAreDistinctAndTheIdentityComesFirst) {
  const std::vector<DepthHypothesis> all = SingleDepthHypotheses(true);
  ASSERT_EQ(all.size(), 14u);
  EXPECT_TRUE(all[0].identity());
  EXPECT_EQ(all[0].Name(), "as fitted");
  std::set<std::string> names;
  for (const DepthHypothesis& h : all) names.insert(h.Name());
  EXPECT_EQ(names.size(), 14u);
  EXPECT_TRUE(all.back().lean_flipped);
  EXPECT_EQ(SingleDepthHypotheses(false).size(), 13u);
  DepthHypothesis h;
  h.lean_flipped = true;
  h.limb_flips = {0, 3, 1, 0};
  EXPECT_EQ(h.Name(), "lean + right arm upper,lower + left leg upper");
}

// The fit started (as an --init without anchor) from the truth with the left knee kicked
// backwards: the same 2D points, the wrong depth. Without hypotheses the fit stays in that basin;
// with them it finds the knee raised towards the camera.
TEST(DepthHypothesesTest, AFitStartedWithTheKneeKickedBackFindsItRaisedTowardsTheCamera) {
  const BodyParams truth = KneeRaisedTowardsTheCamera();
  DepthHypothesis kicked;
  kicked.limb_flips[2] = 3;  // left leg: thigh and shin mirrored
  const BodyParams wrong = ApplyDepthHypothesis(Model(), truth, kicked);
  const PosedBody gt = PoseBody(Model(), truth, false);
  ASSERT_EQ(Side(PoseBody(Model(), wrong, false), 1, 4), -Side(gt, 1, 4));

  std::mt19937_64 rng(3);
  FitInput input;
  input.camera = Camera();
  input.keypoints = SyntheticKeypoints(Model(), MakeBody25ModelPoints(Model()), truth, input.camera, {}, &rng);
  input.init = &wrong;
  FitOptions options;
  options.init_weight = 0.0;
  options.pose_prior = nullptr;  // L2: no prior knowledge of typical knees either way
  options.flip = FlipMode::kNever;
  const FitResult plain = FitBody(Model(), input, options);
  ASSERT_TRUE(plain.ok) << plain.message;
  const PosedBody plain_body = PoseBody(Model(), plain.params, false);
  EXPECT_EQ(Side(plain_body, 1, 4), -Side(gt, 1, 4)) << "the wrong start should stay wrong without hypotheses";

  options.hypotheses.enabled = true;
  options.hypotheses.after_stages = 1;  // --init runs stages 3 and 4: branch after stage 3
  const FitResult r = FitBody(Model(), input, options);
  ASSERT_TRUE(r.ok) << r.message;
  const PosedBody fitted = PoseBody(Model(), r.params, false);
  EXPECT_EQ(Side(fitted, 1, 4), Side(gt, 1, 4));
  EXPECT_EQ(Side(fitted, 4, 7), Side(gt, 4, 7));
  EXPECT_LT(r.mean_error_px, 1.5);
  EXPECT_LT(r.final_energy, plain.final_energy);
  EXPECT_FALSE(r.hypotheses.empty());
  EXPECT_LT(PaMpjpe(r.joints_in_cam, gt.joints), PaMpjpe(plain.joints_in_cam, gt.joints));
}

// The default fit (the shipped lifter, exact points): the lifter puts the raised thigh backwards,
// and its refinement with the detector-level priors stays there (measured 2026-12-22: PA-MPJPE
// 24 cm); the refinement with weaker priors that exact points get follows the points to the right
// side (7 cm).
TEST(DepthHypothesesTest, TheDefaultFitRaisesTheKneeTowardsTheCamera) {
  const BodyParams truth = KneeRaisedTowardsTheCamera();
  const PosedBody gt = PoseBody(Model(), truth, false);
  std::mt19937_64 rng(3);
  FitInput input;
  input.camera = Camera();
  input.keypoints = SyntheticKeypoints(Model(), MakeBody25ModelPoints(Model()), truth, input.camera, {}, &rng);
  FitOptions options;
  options.lifter = testing::ShippedLifter();
  const FitResult r = FitBody(Model(), input, options);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NE(r.flip_decision.find("accurate points"), std::string::npos) << r.flip_decision;
  const PosedBody fitted = PoseBody(Model(), r.params, false);
  EXPECT_EQ(Side(fitted, 1, 4), Side(gt, 1, 4));
  EXPECT_LT(PaMpjpe(r.joints_in_cam, gt.joints), 0.1);
  EXPECT_LT(r.mean_error_px, 1.0);
}

// The shipped keypoint lifter (assets/lifter): the default fit from its estimate alone (no
// starts, no hypotheses) recovers the preset poses seen from the front, from the side and from
// behind, and gets the depth sign of every limb bone that points clearly along the view.
TEST(DepthHypothesesTest, TheShippedLifterFitsThePresetPosesFromEverySide) {
  FitOptions options;
  options.lifter = testing::ShippedLifter();
  options.hypotheses.enabled = false;
  const int bones[8][2] = {{16, 18}, {17, 19}, {18, 20}, {19, 21}, {1, 4}, {2, 5}, {4, 7}, {5, 8}};
  int counted = 0;
  for (const std::string preset : {"sitting", "walking", "arm-raised", "arms-down"}) {
    for (const double yaw : {0.3, 1.4, 2.9}) {
      BodyParams truth;
      PresetPose(preset, &truth);
      const Eigen::Vector3d w = RotationMatrixToAngleAxis(AngleAxisToMatrix(Eigen::Vector3d(0, yaw, 0)) *
                                                          AngleAxisToMatrix(Eigen::Vector3d(M_PI, 0, 0)));
      truth.global_orient = {w.x(), w.y(), w.z()};
      truth.transl = {0.1, 0.0, 3.5};
      const PosedBody gt = PoseBody(Model(), truth, false);
      std::mt19937_64 rng(3);
      FitInput input;
      input.camera = Camera();
      input.keypoints = SyntheticKeypoints(Model(), MakeBody25ModelPoints(Model()), truth, input.camera, {}, &rng);
      const FitResult r = FitBody(Model(), input, options);
      ASSERT_TRUE(r.ok) << preset << " yaw " << yaw << ": " << r.message;
      // The refined estimate, with the priors weaker or not (exact points): no search.
      EXPECT_EQ(r.flip_decision.rfind("lifter estimate refined", 0), 0u) << preset << " yaw " << yaw << ": " << r.flip_decision;
      EXPECT_LT(PaMpjpe(r.joints_in_cam, gt.joints), 0.06) << preset << " yaw " << yaw;
      const PosedBody fitted = PoseBody(Model(), r.params, false);
      for (const auto& b : bones) {
        const Eigen::Vector3d d = gt.joints.row(b[1]) - gt.joints.row(b[0]);
        if (std::abs(d.z()) > 0.5 * d.norm()) {
          ++counted;
          EXPECT_EQ(Side(fitted, b[0], b[1]), Side(gt, b[0], b[1])) << preset << " yaw " << yaw << " bone " << b[1];
        }
      }
    }
  }
  EXPECT_GE(counted, 10);  // bones that point along the view were checked
}

}  // namespace
}  // namespace bodyfit
