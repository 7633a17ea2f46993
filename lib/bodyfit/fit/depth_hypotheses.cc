// SPDX-License-Identifier: MIT
#include "bodyfit/fit/depth_hypotheses.h"

#include <Eigen/Geometry>
#include <cmath>

#include "bodyfit/model/lbs.h"

namespace bodyfit {
namespace {


// World (camera-frame) rotation and position of every joint.
struct WorldJoints {
  std::array<Eigen::Matrix3d, kNumJoints> rotation;
  std::array<Eigen::Vector3d, kNumJoints> position;
};

WorldJoints Forward(const BodyModel& model, const BodyParams& p) {
  double rest[3 * kNumJoints];
  ShapedJoints(model, p.betas.data(), static_cast<int>(p.betas.size()), rest);
  JointTransforms<double> fk;
  ForwardKinematics(p.global_orient.data(), p.body_pose.data(), rest, &fk);
  WorldJoints w;
  for (int j = 0; j < kNumJoints; ++j) {
    w.rotation[j] = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(fk.rotation[j].data());
    w.position[j] = Eigen::Vector3d(fk.position[j].data()) + Eigen::Vector3d(p.transl.data());
  }
  return w;
}

// The smallest rotation taking direction a onto direction b.
Eigen::Matrix3d SmallestRotation(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d u = a.normalized(), v = b.normalized();
  const Eigen::Vector3d axis = u.cross(v);
  const double s = axis.norm(), c = u.dot(v);
  if (s < 1e-12) {
    if (c > 0) return Eigen::Matrix3d::Identity();
    Eigen::Vector3d perp = u.cross(Eigen::Vector3d::UnitX());
    if (perp.norm() < 1e-6) perp = u.cross(Eigen::Vector3d::UnitY());
    return Eigen::AngleAxisd(M_PI, perp.normalized()).toRotationMatrix();
  }
  return Eigen::AngleAxisd(std::atan2(s, c), axis / s).toRotationMatrix();
}

// The point on the camera ray through `through` at distance `length` from `center`, on `side`
// (+1: the far intersection, -1: the near one); the ray's closest point when they do not meet.
// *miss: how far the sphere misses the ray (0 when they meet).
Eigen::Vector3d RayPoint(const Eigen::Vector3d& through, const Eigen::Vector3d& center, double length, int side,
                         double* miss) {
  const Eigen::Vector3d u = through.normalized();
  const double m = u.dot(center);
  const double off_ray = std::sqrt(std::max(0.0, center.squaredNorm() - m * m));
  *miss = std::max(*miss, off_ray - length);
  const double disc = m * m - center.squaredNorm() + length * length;
  return (m + side * std::sqrt(std::max(0.0, disc))) * u;
}

bool IsDescendant(int joint, int ancestor) {
  for (int j = joint; j >= 0; j = kJointParents[j])
    if (j == ancestor) return true;
  return false;
}

// Sets joint j's local rotation so that its world rotation becomes `world` (w: the current pose).
void SetWorldRotation(const WorldJoints& w, int j, const Eigen::Matrix3d& world, BodyParams* p) {
  const int parent = kJointParents[j];
  const Eigen::Matrix3d local = parent < 0 ? world : Eigen::Matrix3d(w.rotation[parent].transpose() * world);
  const Eigen::Vector3d aa = RotationMatrixToAngleAxis(local);
  double* r = p->joint_rotation(j);
  for (int c = 0; c < 3; ++c) r[c] = aa[c];
}

// Turns joint `joint` so that its child `child` lands on the ray through `child_ray` on `side`.
void PlaceOnRay(const BodyModel& model, int joint, int child, const Eigen::Vector3d& child_ray, int side,
                BodyParams* p, double* miss) {
  const WorldJoints w = Forward(model, *p);
  const Eigen::Vector3d bone = w.position[child] - w.position[joint];
  const Eigen::Vector3d target = RayPoint(child_ray, w.position[joint], bone.norm(), side, miss);
  const Eigen::Matrix3d turn = SmallestRotation(bone, target - w.position[joint]);
  SetWorldRotation(w, joint, turn * w.rotation[joint], p);
}

}  // namespace

int BoneDepthSide(const double* parent, const double* child) {
  const Eigen::Vector3d a(parent), c(child);
  return c.norm() >= c.normalized().dot(a) ? 1 : -1;
}

bool DepthHypothesis::identity() const {
  if (lean_flipped) return false;
  for (unsigned f : limb_flips)
    if (f != 0) return false;
  return true;
}

std::string DepthHypothesis::Name() const {
  if (identity()) return "as fitted";
  std::string name = lean_flipped ? "lean" : "";
  for (size_t l = 0; l < kHypothesisLimbs.size(); ++l) {
    if (limb_flips[l] == 0) continue;
    if (!name.empty()) name += " + ";
    name += kHypothesisLimbs[l].name;
    name += limb_flips[l] == 1 ? " upper" : limb_flips[l] == 2 ? " lower" : " upper,lower";
  }
  return name;
}

std::vector<DepthHypothesis> SingleDepthHypotheses(bool with_lean) {
  std::vector<DepthHypothesis> all(1);
  for (size_t l = 0; l < kHypothesisLimbs.size(); ++l)
    for (unsigned flips = 1; flips <= 3; ++flips) {
      DepthHypothesis h;
      h.limb_flips[l] = flips;
      all.push_back(h);
    }
  if (with_lean) {
    DepthHypothesis h;
    h.lean_flipped = true;
    all.push_back(h);
  }
  return all;
}

BodyParams ApplyDepthHypothesis(const BodyModel& model, const BodyParams& params, const DepthHypothesis& h,
                                double* ray_miss, const JointRays* rays) {
  BodyParams p = params;
  double miss = 0.0;
  if (ray_miss != nullptr) *ray_miss = 0.0;
  if (h.identity()) return p;
  const WorldJoints original = Forward(model, params);
  // The ray each joint is placed on: the observed one where given, else its current one.
  auto ray = [&](int j) -> Eigen::Vector3d {
    if (rays != nullptr && (*rays)[j].squaredNorm() > 0) return (*rays)[j];
    return original.position[j];
  };
  auto side = [&](int parent, int child, bool flip) {
    const int s = BoneDepthSide(original.position[parent].data(), original.position[child].data());
    return flip ? -s : s;
  };
  if (h.lean_flipped) {
    PlaceOnRay(model, kSpine1, kNeck, original.position[kNeck], side(kSpine1, kNeck, true), &p, &miss);
    // The head and the shoulders back onto their rays, on the side they were.
    for (const auto& [joint, child] : {std::pair<int, int>{kNeck, kHead}, {kLeftCollar, kLeftShoulder},
                                       {kRightCollar, kRightShoulder}})
      PlaceOnRay(model, joint, child, ray(child), side(joint, child, false), &p, &miss);
  }
  for (size_t l = 0; l < kHypothesisLimbs.size(); ++l) {
    const LimbJoints& limb = kHypothesisLimbs[l];
    // A limb is re-placed when it is mirrored, or when the lean moved its root (the arms).
    const bool root_moved = h.lean_flipped && IsDescendant(limb.root, kSpine1);
    if (h.limb_flips[l] == 0 && !root_moved) continue;
    PlaceOnRay(model, limb.root, limb.middle, ray(limb.middle),
               side(limb.root, limb.middle, h.limb_flips[l] & 1u), &p, &miss);
    PlaceOnRay(model, limb.middle, limb.end, ray(limb.end),
               side(limb.middle, limb.end, h.limb_flips[l] & 2u), &p, &miss);
    // The hand / foot keeps its world orientation.
    SetWorldRotation(Forward(model, p), limb.end, original.rotation[limb.end], &p);
  }
  if (ray_miss != nullptr) *ray_miss = miss;
  return p;
}

}  // namespace bodyfit
