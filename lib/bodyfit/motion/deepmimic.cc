// SPDX-License-Identifier: MIT
#include "bodyfit/motion/deepmimic.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/geometry/rotation.h"

namespace bodyfit {
namespace {

using nlohmann::json;

json ParseJson(std::string_view text, const std::string& source) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    // nlohmann's message names line and column: "parse error at line 3, column 5: ...". Not only
    // parse_error: a number too large for a double ("1e400") is an out_of_range (406).
    BODYFIT_CHECK(false) << source << ": not valid JSON: " << e.what();
  }
  return json();
}

double NumberField(const json& object, const char* key, const std::string& where, const std::string& source) {
  const auto it = object.find(key);
  BODYFIT_CHECK(it != object.end()) << source << ": " << where << "." << key << ": missing";
  BODYFIT_CHECK(it->is_number()) << source << ": " << where << "." << key << ": not a number";
  return it->get<double>();
}

int ValuesOf(DeepMimicJointType type) {
  switch (type) {
    case DeepMimicJointType::kRoot: return 7;
    case DeepMimicJointType::kSpherical: return 4;
    case DeepMimicJointType::kRevolute: return 1;
    case DeepMimicJointType::kFixed: return 0;
  }
  return 0;
}

}  // namespace

int DeepMimicCharacter::pose_size() const {
  int n = 0;
  for (const DeepMimicJoint& j : joints) n += ValuesOf(j.type);
  return n;
}

DeepMimicCharacter ParseDeepMimicCharacter(std::string_view text, const std::string& source) {
  const json doc = ParseJson(text, source);
  BODYFIT_CHECK(doc.is_object() && doc.contains("Skeleton") && doc["Skeleton"].is_object() &&
                doc["Skeleton"].contains("Joints") && doc["Skeleton"]["Joints"].is_array())
      << source << ": Skeleton.Joints: missing or not an array";
  const json& joints = doc["Skeleton"]["Joints"];
  BODYFIT_CHECK(!joints.empty()) << source << ": Skeleton.Joints: empty";
  DeepMimicCharacter character;
  character.source = source;
  for (size_t i = 0; i < joints.size(); ++i) {
    const json& j = joints[i];
    const std::string where = "Skeleton.Joints[" + std::to_string(i) + "]";
    BODYFIT_CHECK(j.is_object()) << source << ": " << where << ": not an object";
    BODYFIT_CHECK(NumberField(j, "ID", where, source) == static_cast<double>(i))
        << source << ": " << where << ".ID: joints must be listed in ID order 0, 1, ...";
    DeepMimicJoint joint;
    BODYFIT_CHECK(j.contains("Name") && j["Name"].is_string()) << source << ": " << where << ".Name: missing";
    joint.name = j["Name"].get<std::string>();
    BODYFIT_CHECK(j.contains("Type") && j["Type"].is_string()) << source << ": " << where << ".Type: missing";
    const std::string type = j["Type"].get<std::string>();
    const double parent = NumberField(j, "Parent", where, source);
    BODYFIT_CHECK(parent == std::floor(parent) && parent >= -1 && parent < static_cast<double>(i))
        << source << ": " << where << ".Parent: " << parent << " (must be -1 or an earlier joint's ID)";
    joint.parent = static_cast<int>(parent);
    if (type == "none") {
      BODYFIT_CHECK(joint.parent < 0 && i == 0) << source << ": " << where << ".Type: 'none' only for the root (joint 0)";
      joint.type = DeepMimicJointType::kRoot;
    } else if (type == "spherical") {
      joint.type = DeepMimicJointType::kSpherical;
    } else if (type == "revolute") {
      joint.type = DeepMimicJointType::kRevolute;
    } else if (type == "fixed") {
      joint.type = DeepMimicJointType::kFixed;
    } else {
      BODYFIT_CHECK(false) << source << ": " << where << ".Type: '" << type
                           << "' (expected none, spherical, revolute or fixed)";
    }
    BODYFIT_CHECK(joint.type == DeepMimicJointType::kRoot || joint.parent >= 0)
        << source << ": " << where << ".Parent: only the root may have no parent";
    joint.attach = Eigen::Vector3d(NumberField(j, "AttachX", where, source), NumberField(j, "AttachY", where, source),
                                   NumberField(j, "AttachZ", where, source));
    for (const char* key : {"AttachThetaX", "AttachThetaY", "AttachThetaZ"})
      if (j.contains(key)) {
        BODYFIT_CHECK(NumberField(j, key, where, source) == 0.0)
            << source << ": " << where << "." << key << ": non-zero attach rotations are not supported";
      }
    character.joints.push_back(joint);
  }
  BODYFIT_CHECK(character.joints[0].type == DeepMimicJointType::kRoot)
      << source << ": Skeleton.Joints[0].Type: the first joint must be the root ('none')";
  return character;
}

DeepMimicCharacter ReadDeepMimicCharacter(const std::string& path) {
  return ParseDeepMimicCharacter(ReadFileToString(path), path);
}

DeepMimicClip ParseDeepMimicMotion(std::string_view text, const std::string& source,
                                   const DeepMimicCharacter& character) {
  const json doc = ParseJson(text, source);
  BODYFIT_CHECK(doc.is_object() && doc.contains("Frames") && doc["Frames"].is_array())
      << source << ": Frames: missing or not an array";
  DeepMimicClip clip;
  clip.source = source;
  if (doc.contains("Loop") && doc["Loop"].is_string()) clip.loop = doc["Loop"].get<std::string>();
  clip.pose_size = character.pose_size();
  const json& frames = doc["Frames"];
  BODYFIT_CHECK(!frames.empty()) << source << ": Frames: no frames";
  for (size_t f = 0; f < frames.size(); ++f) {
    const json& row = frames[f];
    const std::string where = "Frames[" + std::to_string(f) + "]";
    BODYFIT_CHECK(row.is_array()) << source << ": " << where << ": not an array";
    BODYFIT_CHECK(static_cast<int>(row.size()) == clip.pose_size + 1)
        << source << ": " << where << ": " << row.size() << " values, expected " << clip.pose_size + 1
        << " (duration + " << clip.pose_size << " pose values for " << character.source << ")";
    for (size_t i = 0; i < row.size(); ++i)
      BODYFIT_CHECK(row[i].is_number() && std::isfinite(row[i].get<double>()))
          << source << ": " << where << "[" << i << "]: not a finite number";
    const double dt = row[0].get<double>();
    BODYFIT_CHECK(dt >= 0) << source << ": " << where << "[0]: negative frame duration " << dt;
    clip.durations.push_back(dt);
    const size_t base = clip.poses.size();
    for (size_t i = 1; i < row.size(); ++i) clip.poses.push_back(row[i].get<double>());
    // Normalise quaternions (root rotation and spherical joints).
    int k = 0;
    for (const DeepMimicJoint& joint : character.joints) {
      int q = -1;
      if (joint.type == DeepMimicJointType::kRoot) q = k + 3;
      if (joint.type == DeepMimicJointType::kSpherical) q = k;
      if (q >= 0) {
        double* v = clip.poses.data() + base + q;
        const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
        BODYFIT_CHECK(n > 0.5 && n < 2.0)
            << source << ": " << where << "[" << q + 1 << ".." << q + 4 << "]: " << joint.name
            << " quaternion (w,x,y,z) has norm " << n << " (expected about 1; 0.5..2 is normalised, as DeepMimic does)";
        for (int c = 0; c < 4; ++c) v[c] /= n;
      }
      k += ValuesOf(joint.type);
    }
  }
  return clip;
}

DeepMimicClip ReadDeepMimicMotion(const std::string& path, const DeepMimicCharacter& character) {
  return ParseDeepMimicMotion(ReadFileToString(path), path, character);
}

Motion DeepMimicToMotion(const DeepMimicCharacter& character, const DeepMimicClip& clip) {
  BODYFIT_CHECK(clip.pose_size == character.pose_size())
      << clip.source << ": motion does not match character " << character.source;
  Motion motion;
  motion.source = clip.source;
  for (const DeepMimicJoint& j : character.joints) motion.skeleton.Add(j.name, j.parent, j.attach);
  const int N = motion.skeleton.num_joints();
  double t = 0;
  for (int f = 0; f < clip.num_frames(); ++f) {
    const double* v = clip.pose(f);
    MotionFrame frame;
    frame.world_from_joint.resize(N);
    frame.position.resize(N);
    int k = 0;
    for (int j = 0; j < N; ++j) {
      const DeepMimicJoint& joint = character.joints[j];
      Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
      switch (joint.type) {
        case DeepMimicJointType::kRoot:
          frame.position[j] = Eigen::Vector3d(v[k], v[k + 1], v[k + 2]);
          frame.world_from_joint[j] = QuaternionFromWxyz(v + k + 3).toRotationMatrix();
          break;
        case DeepMimicJointType::kSpherical:
          local = QuaternionFromWxyz(v + k).toRotationMatrix();
          break;
        case DeepMimicJointType::kRevolute:
          local = AxisRotation(2, v[k]);
          break;
        case DeepMimicJointType::kFixed:
          break;
      }
      k += ValuesOf(joint.type);
      if (joint.parent >= 0) {
        frame.world_from_joint[j] = frame.world_from_joint[joint.parent] * local;
        frame.position[j] = frame.position[joint.parent] + frame.world_from_joint[joint.parent] * joint.attach;
      }
    }
    motion.times.push_back(t);
    t += clip.durations[f];
    motion.frames.push_back(std::move(frame));
  }
  return motion;
}

}  // namespace bodyfit
