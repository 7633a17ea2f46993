// SPDX-License-Identifier: MIT
#include "bodyfit/motion/joint_map.h"

#include <sstream>
#include <vector>

#include "bodyfit/core/error.h"

namespace bodyfit {
namespace {

// One row per SMPL joint 0..21: source joint, bone end. "*" marks an interpolated joint.
struct Row {
  const char* source;
  const char* bone_end;
};

JointMap Build(const std::string& scheme, const std::array<Row, 22>& rows) {
  JointMap map;
  map.scheme = scheme;
  for (int j = 0; j < 22; ++j) {
    const std::string s = rows[j].source;
    if (s == "*") {
      map.interpolated[j] = true;
    } else {
      map.source[j] = s;
    }
    map.bone_end[j] = rows[j].bone_end;
  }
  return map;
}

const std::vector<std::string>& Schemes() {
  static const std::vector<std::string> schemes = {"bandai", "cmu-amc2bvh", "cmu-3dsmax", "cmu-daz",
                                                    "asf",    "deepmimic",   "accad"};
  return schemes;
}

}  // namespace

JointMap JointMapForScheme(const std::string& scheme) {
  // SMPL order: pelvis, l_hip, r_hip, spine1, l_knee, r_knee, spine2, l_ankle, r_ankle, spine3,
  // l_foot, r_foot, neck, l_collar, r_collar, head, l_shoulder, r_shoulder, l_elbow, r_elbow,
  // l_wrist, r_wrist.
  if (scheme == "bandai")
    return Build(scheme, {{{"Hips", ""},           {"UpperLeg_L", "LowerLeg_L"}, {"UpperLeg_R", "LowerLeg_R"},
                           {"Spine", ""},          {"LowerLeg_L", "Foot_L"},     {"LowerLeg_R", "Foot_R"},
                           {"*", ""},              {"Foot_L", "Toes_L"},         {"Foot_R", "Toes_R"},
                           {"Chest", ""},          {"Toes_L", ""},               {"Toes_R", ""},
                           {"Neck", ""},           {"Shoulder_L", ""},           {"Shoulder_R", ""},
                           {"Head", ""},           {"UpperArm_L", "LowerArm_L"}, {"UpperArm_R", "LowerArm_R"},
                           {"LowerArm_L", "Hand_L"}, {"LowerArm_R", "Hand_R"},   {"Hand_L", ""},
                           {"Hand_R", ""}}});
  if (scheme == "cmu-amc2bvh")
    return Build(scheme, {{{"Hips", ""},               {"LeftUpLeg", "LeftLeg"},     {"RightUpLeg", "RightLeg"},
                           {"LowerBack", ""},          {"LeftLeg", "LeftFoot"},      {"RightLeg", "RightFoot"},
                           {"Spine", ""},              {"LeftFoot", "LeftToeBase"},  {"RightFoot", "RightToeBase"},
                           {"Spine1", ""},             {"LeftToeBase", ""},          {"RightToeBase", ""},
                           {"Neck1", ""},              {"LeftShoulder", ""},         {"RightShoulder", ""},
                           {"Head", ""},               {"LeftArm", "LeftForeArm"},   {"RightArm", "RightForeArm"},
                           {"LeftForeArm", "LeftHand"}, {"RightForeArm", "RightHand"}, {"LeftFingerBase", ""},
                           {"RightFingerBase", ""}}});
  if (scheme == "cmu-3dsmax")
    return Build(scheme, {{{"Hips", ""},                 {"LeftHip", "LeftKnee"},          {"RightHip", "RightKnee"},
                           {"lowerback", ""},            {"LeftKnee", "LeftAnkle"},        {"RightKnee", "RightAnkle"},
                           {"Chest", ""},                {"LeftAnkle", "LeftToe"},         {"RightAnkle", "RightToe"},
                           {"Chest2", ""},               {"LeftToe", ""},                  {"RightToe", ""},
                           {"Neck", ""},                 {"LeftCollar", ""},               {"RightCollar", ""},
                           {"Head", ""},                 {"LeftShoulder", "LeftElbow"},    {"RightShoulder", "RightElbow"},
                           {"LeftElbow", "LeftWrist"},   {"RightElbow", "RightWrist"},     {"lhand", ""},
                           {"rhand", ""}}});
  if (scheme == "cmu-daz")
    return Build(scheme, {{{"hip", ""},             {"lThigh", "lShin"},     {"rThigh", "rShin"},
                           {"abdomen", ""},         {"lShin", "lFoot"},      {"rShin", "rFoot"},
                           {"*", ""},               {"lFoot", "lFoot_end"},  {"rFoot", "rFoot_end"},
                           {"chest", ""},           {"", ""},                {"", ""},
                           {"neck", ""},            {"lCollar", ""},         {"rCollar", ""},
                           {"head", ""},            {"lShldr", "lForeArm"},  {"rShldr", "rForeArm"},
                           {"lForeArm", "lHand"},   {"rForeArm", "rHand"},   {"lHand", ""},
                           {"rHand", ""}}});
  if (scheme == "asf")
    return Build(scheme, {{{"root", ""},            {"lfemur", "ltibia"},   {"rfemur", "rtibia"},
                           {"lowerback", ""},       {"ltibia", "lfoot"},    {"rtibia", "rfoot"},
                           {"upperback", ""},       {"lfoot", "ltoes"},     {"rfoot", "rtoes"},
                           {"thorax", ""},          {"ltoes", ""},          {"rtoes", ""},
                           {"upperneck", ""},       {"lclavicle", ""},      {"rclavicle", ""},
                           {"head", ""},            {"lhumerus", "lradius"}, {"rhumerus", "rradius"},
                           {"lradius", "lwrist"},   {"rradius", "rwrist"},  {"lhand", ""},
                           {"rhand", ""}}});
  if (scheme == "deepmimic")
    return Build(scheme, {{{"root", ""},            {"left_hip", "left_knee"},       {"right_hip", "right_knee"},
                           {"*", ""},               {"left_knee", "left_ankle"},     {"right_knee", "right_ankle"},
                           {"*", ""},               {"left_ankle", ""},              {"right_ankle", ""},
                           {"chest", ""},           {"", ""},                        {"", ""},
                           {"*", ""},               {"", ""},                        {"", ""},
                           {"neck", ""},            {"left_shoulder", "left_elbow"}, {"right_shoulder", "right_elbow"},
                           {"left_elbow", "left_wrist"}, {"right_elbow", "right_wrist"}, {"", ""},
                           {"", ""}}});
  if (scheme == "accad")
    return Build(scheme, {{{"Hips", ""},                {"LeftUpLeg", "LeftLeg"},      {"RightUpLeg", "RightLeg"},
                           {"ToSpine", ""},             {"LeftLeg", "LeftFoot"},       {"RightLeg", "RightFoot"},
                           {"Spine", ""},               {"LeftFoot", "LeftToeBase"},   {"RightFoot", "RightToeBase"},
                           {"Spine1", ""},              {"LeftToeBase", ""},           {"RightToeBase", ""},
                           {"Neck", ""},                {"LeftShoulder", ""},          {"RightShoulder", ""},
                           {"Head", ""},                {"LeftArm", "LeftForeArm"},    {"RightArm", "RightForeArm"},
                           {"LeftForeArm", "LeftHand"}, {"RightForeArm", "RightHand"}, {"LeftHand", ""},
                           {"RightHand", ""}}});
  BODYFIT_CHECK(false) << "unknown joint map scheme '" << scheme << "'";
  return JointMap();
}

ResolvedJointMap ResolveJointMap(const JointMap& map, const MotionSkeleton& skeleton, const std::string& source) {
  ResolvedJointMap r;
  for (int j = 0; j < kNumJoints; ++j) {
    r.source[j] = -1;
    r.bone_end[j] = -1;
    r.interpolated[j] = map.interpolated[j];
    if (!map.source[j].empty()) {
      r.source[j] = skeleton.Find(map.source[j]);
      BODYFIT_CHECK(r.source[j] >= 0) << source << ": no joint '" << map.source[j] << "' (for SMPL "
                                      << JointNames()[j] << ", scheme " << map.scheme << ")";
    }
    if (!map.bone_end[j].empty()) {
      r.bone_end[j] = skeleton.Find(map.bone_end[j]);
      BODYFIT_CHECK(r.bone_end[j] >= 0) << source << ": no joint '" << map.bone_end[j] << "' (bone end for SMPL "
                                        << JointNames()[j] << ", scheme " << map.scheme << ")";
    }
  }
  return r;
}

JointMap DetectJointMap(const MotionSkeleton& skeleton, const std::string& source) {
  std::ostringstream missing;
  for (const std::string& scheme : Schemes()) {
    const JointMap map = JointMapForScheme(scheme);
    std::string first_missing;
    for (int j = 0; j < kNumJoints && first_missing.empty(); ++j) {
      if (!map.source[j].empty() && skeleton.Find(map.source[j]) < 0) first_missing = map.source[j];
      if (!map.bone_end[j].empty() && skeleton.Find(map.bone_end[j]) < 0) first_missing = map.bone_end[j];
    }
    if (first_missing.empty()) return map;
    missing << " " << scheme << " (no " << first_missing << ")";
  }
  BODYFIT_CHECK(false) << source << ": the skeleton matches no known joint naming scheme:" << missing.str();
  return JointMap();
}

}  // namespace bodyfit
