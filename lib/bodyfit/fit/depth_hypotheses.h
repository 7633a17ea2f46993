// SPDX-License-Identifier: MIT
// Limb-depth hypotheses (kinematic jumps, Sminchisescu & Triggs 2003): a monocular keypoint fixes
// each joint only up to its camera ray, so a bone of length L from a placed parent joint can end at
// either of the two points where the ray meets the sphere of radius L around the parent. Mirroring
// a bone's child to the other point keeps every 2D projection and changes the bone's depth sign:
// the jump a gradient-based fit cannot make (it must pass through the limb pointing along the ray).
//
// A hypothesis chooses, for each of the four limbs (arm: shoulder -> elbow -> wrist, leg: hip ->
// knee -> ankle), which of its two bones are mirrored, and whether the upper body leans the other
// way (the neck mirrored about the spine's base). ApplyDepthHypothesis solves the joint rotations
// that put the chosen joints on their rays:
//   - the shoulder/hip, elbow/knee and spine1 rotations turn their bone by the smallest rotation
//     onto the new direction (so the bone's twist is kept);
//   - after a lean the neck, collars and arms are re-placed so that the head, the shoulders and
//     the arm joints are back on their rays with their depth signs kept;
//   - the wrist and ankle keep their world orientation (the hand and foot point as before).
// Joints on a mirrored bone keep their projections exactly when the ray meets the sphere; where it
// misses (a bone longer than its ray allows after the root moved), the child goes to the ray's
// closest point to the parent's sphere, and the fit's next iterations settle it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "bodyfit/model/body_model.h"
#include "bodyfit/model/body_params.h"

namespace bodyfit {

// The limbs, as (root, middle, end) joints in SMPL order.
struct LimbJoints {
  int root, middle, end;
  const char* name;
};
constexpr std::array<LimbJoints, 4> kHypothesisLimbs = {{
    {16, 18, 20, "left arm"},
    {17, 19, 21, "right arm"},
    {1, 4, 7, "left leg"},
    {2, 5, 8, "right leg"},
}};

struct DepthHypothesis {
  // Per limb of kHypothesisLimbs: bit 0 mirrors the upper bone (upper arm / thigh), bit 1 the
  // lower bone (forearm / shin).
  std::array<unsigned, 4> limb_flips{};
  bool lean_flipped = false;  // upper body mirrored about spine1 (leaning the other way)

  bool identity() const;
  // "as fitted", or e.g. "lean + left arm upper + right leg upper,lower".
  std::string Name() const;
};

// The identity, then each limb's three mirrors alone (upper, lower, both), then (with_lean) the
// lean alone: 13 or 14 hypotheses that each change one part of the body.
std::vector<DepthHypothesis> SingleDepthHypotheses(bool with_lean);

// The params with the hypothesis applied (camera frame: the rays go through the origin). Shape,
// translation and every joint outside the mirrored chains keep their values. *ray_miss (if
// given) receives the largest distance (m) by which a placed joint's sphere misses its ray: 0
// when every projection is kept exactly.
//
// `rays` (optional): per SMPL joint, a camera-frame direction of the ray to put it on (e.g. from
// its detected keypoint), or zero to keep the joint's current ray. With rays, a re-placed joint
// also moves onto its observed ray, so a hypothesis made before the 2D fit has converged starts
// on the keypoints.
using JointRays = std::array<Eigen::Vector3d, kNumJoints>;
BodyParams ApplyDepthHypothesis(const BodyModel& model, const BodyParams& params, const DepthHypothesis& h,
                                double* ray_miss = nullptr, const JointRays* rays = nullptr);

// The sign of a bone's depth about its parent, as the hypotheses see it: +1 when the child is the
// far one of the two ray-sphere intersections (the bone points away from the camera), -1 when it
// is the near one. Positions in the camera frame.
int BoneDepthSide(const double* parent, const double* child);

}  // namespace bodyfit
