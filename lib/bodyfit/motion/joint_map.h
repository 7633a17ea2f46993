// SPDX-License-Identifier: MIT
// Which source joint drives each SMPL joint, for every skeleton naming scheme in shared/data/mocap,
// and which source joint ends the bone that starts there (for hinge axes, ankle swing and checks).
//
//   scheme        files                                      spine1/2/3                 neck / head
//   bandai        Bandai Namco BVH (Hips, UpperLeg_L, ...)   Spine / (slerp) / Chest    Neck / Head
//   cmu-amc2bvh   CMU BVH, MotionBuilder names (LeftUpLeg)   LowerBack / Spine / Spine1 Neck1 / Head
//   cmu-3dsmax    CMU BVH, 3dsMax names (LeftHip, LeftKnee)  lowerback / Chest / Chest2 Neck / Head
//   cmu-daz       CMU BVH, Daz names (hip, lThigh, lShin)    abdomen / (slerp) / chest  neck / head
//   asf           CMU and HDM05 ASF/AMC (lfemur, ltibia)     lowerback/upperback/thorax upperneck / head
//   deepmimic     humanoid3d (chest, neck, left_hip)         (split of chest)           (split of neck)
//   accad         ACCAD MotionBuilder BVH (Hips, ToSpine)    ToSpine / Spine / Spine1   Neck / Head
//
// cmu-daz also reads the cgspeed "Daz-friendly" CMU release of shared/data/mocap/sitting_crouching
// (root hip, 42 joints; lButtock between hip and lThigh, fingers and eyes not mapped; no toes, so
// the SMPL feet keep zero local rotation and the ankle follows the foot's end site). accad is the
// 22-joint skeleton of ACCAD's Open Motion Project BVH (Female1: Hips -> ToSpine -> Spine ->
// Spine1 -> {Neck -> Head, LeftShoulder -> LeftArm -> LeftForeArm -> LeftHand}, LeftUpLeg ->
// LeftLeg -> LeftFoot -> LeftToeBase, same Right*; all ZXY, cm). Its names overlap cmu-amc2bvh's
// but it has no LowerBack / Neck1 / LeftFingerBase, so detection cannot confuse the two.
//
// SMPL joints without a source are either interpolated (spine2 of Bandai and Daz, spine1/spine2 and
// neck of DeepMimic: world rotations slerped between the mapped joints above and below, so the
// source rotation is split evenly) or keep zero local rotation (hands 22/23 always; toes, wrists
// and collars where the source has none).
#pragma once

#include <array>
#include <string>

#include "bodyfit/model/skeleton.h"
#include "bodyfit/motion/motion.h"

namespace bodyfit {

struct JointMap {
  std::string scheme;  // one of the names above
  std::array<std::string, kNumJoints> source;    // "" = no source joint
  std::array<std::string, kNumJoints> bone_end;  // "" = none; set for hips, knees, ankles, shoulders, elbows
  std::array<bool, kNumJoints> interpolated{};   // spine/neck joints filled by slerp
};

// The map for a scheme name above; throws Error for an unknown name.
JointMap JointMapForScheme(const std::string& scheme);

// The scheme whose joint names the skeleton has (checked in the order of the table above), or
// throws Error naming the source and the joints each scheme lacks.
JointMap DetectJointMap(const MotionSkeleton& skeleton, const std::string& source);

// Source joint indices of a map on one skeleton (-1 where the map has no joint).
struct ResolvedJointMap {
  std::array<int, kNumJoints> source;
  std::array<int, kNumJoints> bone_end;
  std::array<bool, kNumJoints> interpolated{};
};
// Throws Error naming the first joint of the map that the skeleton lacks.
ResolvedJointMap ResolveJointMap(const JointMap& map, const MotionSkeleton& skeleton, const std::string& source);

}  // namespace bodyfit
