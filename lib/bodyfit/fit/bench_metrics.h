// SPDX-License-Identifier: MIT
// Error measures of the hard benchmark (tools/bench/hard_suite.cc) that go beyond MPJPE: PA-MPJPE
// over a joint subset, limb depth flips, torso lean, limb-length ratios. All joints are the 24 SMPL
// joints in the camera frame (OpenCV: x right, y down, z forward), metres.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace bodyfit {

using Joints24 = Eigen::Matrix<double, 24, 3>;

// The 12 limb joints of the headline PA-MPJPE (LSP/H36M-style): hips, knees, ankles, shoulders,
// elbows, wrists (SMPL joint ids, left first).
const std::vector<int>& LimbJointIds();

// A limb bone from `parent` to `child` (SMPL joint ids).
struct LimbBone {
  const char* name;  // "L upper arm", ..., "R shin"
  int parent;
  int child;
};
constexpr int kNumLimbBones = 8;
// Upper arms (shoulder -> elbow), forearms (elbow -> wrist), thighs (hip -> knee), shins
// (knee -> ankle); left before right in each pair, in that order.
const std::array<LimbBone, kNumLimbBones>& LimbBones();

// Mean joint error (m) over `joints` after the similarity Procrustes alignment (rotation,
// translation, scale) of `a` onto `b` computed on those same joints. With all 24 joints it equals
// PaMpjpe (synthetic.h).
double PaMpjpeOver(const Joints24& a, const Joints24& b, const std::vector<int>& joints);

// Per limb bone: |z(child) - z(parent)| / |child - parent| in `joints_in_cam` (0 for a zero-length
// bone): 1 for a bone pointing straight at or away from the camera, 0 for one parallel to the image.
std::array<double, kNumLimbBones> LimbDepthFractions(const Joints24& joints_in_cam);

// Limb depth flips of a fit, per limb bone: -1 where the bone is not counted (its true depth
// component |dz| is at most `min_depth_fraction` of its true length: its depth sign is not
// meaningful), 1 where the fitted dz = z(child) - z(parent) has the opposite sign of the true one
// (the limb points towards the camera instead of away, or the reverse), 0 otherwise. Both in the
// camera frame, no alignment (the depth order is what the camera's ambiguity is about).
std::array<int, kNumLimbBones> LimbDepthFlips(const Joints24& fitted_in_cam, const Joints24& true_in_cam,
                                              double min_depth_fraction = 0.2);

// Torso lean error (degrees): the angle between the fitted and the true pelvis -> neck direction
// in the camera frame (no alignment). It shows a torso leaning towards the camera where it leans
// away (its depth tilt) and any global tilt; the image-plane part is small when the 2D fit is good.
double TorsoLeanErrorDeg(const Joints24& fitted_in_cam, const Joints24& true_in_cam);

// Fitted / true limb length, lengths summed along the chain (pose-independent): legs hip -> knee ->
// ankle, arms shoulder -> elbow -> wrist, each the mean of left and right; `mean` is the mean of the
// four chains' ratios. Metres in both, so a body fitted too small (and too near) reads < 1.
struct LimbLengthRatios {
  double leg = 1.0;
  double arm = 1.0;
  double mean = 1.0;
};
LimbLengthRatios LimbLengthRatio(const Joints24& fitted, const Joints24& truth);

}  // namespace bodyfit
