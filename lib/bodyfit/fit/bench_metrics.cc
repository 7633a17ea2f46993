// SPDX-License-Identifier: MIT
#include "bodyfit/fit/bench_metrics.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cassert>
#include <cmath>

#include "bodyfit/model/skeleton.h"

namespace bodyfit {

const std::vector<int>& LimbJointIds() {
  static const std::vector<int> ids = {kLeftHip,      kRightHip,      kLeftKnee,  kRightKnee,
                                       kLeftAnkle,    kRightAnkle,    kLeftShoulder, kRightShoulder,
                                       kLeftElbow,    kRightElbow,    kLeftWrist, kRightWrist};
  return ids;
}

const std::array<LimbBone, kNumLimbBones>& LimbBones() {
  static const std::array<LimbBone, kNumLimbBones> bones = {{
      {"L upper arm", kLeftShoulder, kLeftElbow},
      {"R upper arm", kRightShoulder, kRightElbow},
      {"L forearm", kLeftElbow, kLeftWrist},
      {"R forearm", kRightElbow, kRightWrist},
      {"L thigh", kLeftHip, kLeftKnee},
      {"R thigh", kRightHip, kRightKnee},
      {"L shin", kLeftKnee, kLeftAnkle},
      {"R shin", kRightKnee, kRightAnkle},
  }};
  return bones;
}

double PaMpjpeOver(const Joints24& a, const Joints24& b, const std::vector<int>& joints) {
  assert(!joints.empty());
  const int n = static_cast<int>(joints.size());
  Eigen::MatrixX3d A(n, 3), B(n, 3);
  for (int i = 0; i < n; ++i) {
    A.row(i) = a.row(joints[i]);
    B.row(i) = b.row(joints[i]);
  }
  const Eigen::RowVector3d ma = A.colwise().mean(), mb = B.colwise().mean();
  A.rowwise() -= ma;
  B.rowwise() -= mb;
  // Umeyama: B ~ s R A with R = V D U^T from the SVD of A^T B = U S V^T.
  const Eigen::Matrix3d M = A.transpose() * B;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  const double norm = A.squaredNorm();
  const double s = norm > 0 ? (svd.singularValues().asDiagonal() * D).trace() / norm : 1.0;
  const Eigen::MatrixX3d aligned = (s * (R * A.transpose())).transpose();
  return (aligned - B).rowwise().norm().mean();
}

std::array<double, kNumLimbBones> LimbDepthFractions(const Joints24& joints_in_cam) {
  std::array<double, kNumLimbBones> f{};
  for (int k = 0; k < kNumLimbBones; ++k) {
    const Eigen::Vector3d d =
        (joints_in_cam.row(LimbBones()[k].child) - joints_in_cam.row(LimbBones()[k].parent)).transpose();
    const double len = d.norm();
    f[k] = len > 0 ? std::abs(d.z()) / len : 0.0;
  }
  return f;
}

std::array<int, kNumLimbBones> LimbDepthFlips(const Joints24& fitted_in_cam, const Joints24& true_in_cam,
                                              double min_depth_fraction) {
  std::array<int, kNumLimbBones> flips{};
  for (int k = 0; k < kNumLimbBones; ++k) {
    const LimbBone& b = LimbBones()[k];
    const Eigen::Vector3d t = (true_in_cam.row(b.child) - true_in_cam.row(b.parent)).transpose();
    const double fz = fitted_in_cam(b.child, 2) - fitted_in_cam(b.parent, 2);
    if (!(std::abs(t.z()) > min_depth_fraction * t.norm())) {
      flips[k] = -1;
      continue;
    }
    flips[k] = (fz > 0) != (t.z() > 0) ? 1 : 0;
  }
  return flips;
}

double TorsoLeanErrorDeg(const Joints24& fitted_in_cam, const Joints24& true_in_cam) {
  const Eigen::Vector3d f = (fitted_in_cam.row(kNeck) - fitted_in_cam.row(kPelvis)).transpose();
  const Eigen::Vector3d t = (true_in_cam.row(kNeck) - true_in_cam.row(kPelvis)).transpose();
  return std::atan2(f.cross(t).norm(), f.dot(t)) * 180.0 / M_PI;
}

LimbLengthRatios LimbLengthRatio(const Joints24& fitted, const Joints24& truth) {
  auto chain = [](const Joints24& j, int a, int b, int c) {
    return (j.row(b) - j.row(a)).norm() + (j.row(c) - j.row(b)).norm();
  };
  const double l_leg = chain(fitted, kLeftHip, kLeftKnee, kLeftAnkle) / chain(truth, kLeftHip, kLeftKnee, kLeftAnkle);
  const double r_leg =
      chain(fitted, kRightHip, kRightKnee, kRightAnkle) / chain(truth, kRightHip, kRightKnee, kRightAnkle);
  const double l_arm = chain(fitted, kLeftShoulder, kLeftElbow, kLeftWrist) /
                       chain(truth, kLeftShoulder, kLeftElbow, kLeftWrist);
  const double r_arm = chain(fitted, kRightShoulder, kRightElbow, kRightWrist) /
                       chain(truth, kRightShoulder, kRightElbow, kRightWrist);
  LimbLengthRatios r;
  r.leg = 0.5 * (l_leg + r_leg);
  r.arm = 0.5 * (l_arm + r_arm);
  r.mean = 0.25 * (l_leg + r_leg + l_arm + r_arm);
  return r;
}

}  // namespace bodyfit
