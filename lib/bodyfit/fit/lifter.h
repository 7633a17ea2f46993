// SPDX-License-Identifier: MIT
// The keypoint lifter: a small MLP that maps one person's BODY_25 keypoints (and the camera's
// intrinsics) to a 3D pose, trained on synthetic views of mocap poses (tools/train_lifter). The
// fit refines its estimate (FitOptions::lifter, lifter_use): where the points leave a limb's depth
// open, the lifter has learned which way such limbs usually point.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "bodyfit/geometry/camera.h"
#include "bodyfit/model/body_params.h"

namespace bodyfit {

// Input: per BODY_25 point (x, y, confidence) with x, y the point's normalised image ray
// ((u - cx) / fx, (v - cy) / fy) minus the person's centre, over the person's scale (both from the
// confident points); points below min_confidence are (0, 0, 0). Then the centre's ray (x, y) and
// log of the scale.
constexpr int kLifterInputs = 25 * 3 + 3;
// Output: 22 rotations (the global orientation in the camera frame, then body joints 1..21), each
// as the first two columns of its rotation matrix (6 numbers, Zhou et al. 2019).
constexpr int kLifterRotations = 22;
constexpr int kLifterOutputs = kLifterRotations * 6;

struct LifterInput {
  bool ok = false;  // false: fewer than 3 confident torso points (shoulders, hips) or 6 points
  std::array<float, kLifterInputs> x{};
};

LifterInput MakeLifterInput(const Eigen::Matrix<double, 25, 3>& keypoints, const PinholeCamera& camera,
                            double min_confidence);

// The 6D representation of the 22 rotations of `params` (global orientation and joints 1..21).
std::array<float, kLifterOutputs> LifterTarget(const BodyParams& params);

// Body parameters from a network output: global orientation and joints 1..21 (Gram-Schmidt of
// each 6D pair), hands at rest, betas 0, translation 0.
BodyParams LifterOutputToParams(const float* output);

// The keypoints of the mirror image (x mirrored about the principal point, left and right points
// swapped), and the network output that describes the mirrored body (left and right joints swapped,
// each rotation mirrored about the camera's and the body's x axis).
Eigen::Matrix<double, 25, 3> MirrorKeypoints(const Eigen::Matrix<double, 25, 3>& keypoints, const PinholeCamera& camera);
std::array<float, kLifterOutputs> MirrorOutput(const std::array<float, kLifterOutputs>& output);

// The network: input standardisation, a first layer, residual blocks h += relu(B relu(A h)), and
// a linear output layer, all float32, from a `.blf` file (tools/train_lifter/train_lifter.py
// writes it: magic "\x89BLF\r\n\x1a\n", uint32 version, header length, header CRC-32, payload
// CRC-32, a JSON header with the architecture, licence and provenance, then the float32 payload).
class KeypointLifter {
 public:
  // Throws Error naming `source` and what is wrong (magic, version, sizes, CRC, architecture).
  static KeypointLifter Parse(const std::string& bytes, const std::string& source);
  static KeypointLifter Load(const std::string& path);

  // The network's output for one input (kLifterOutputs floats).
  std::array<float, kLifterOutputs> Run(const std::array<float, kLifterInputs>& x) const;
  // The estimate for one person: global orientation (camera frame) and joints 1..21; false when
  // the keypoints do not make an input (LifterInput::ok). With mirror_average, the network also
  // sees the mirror image of the keypoints (x about the principal point, left and right swapped);
  // its answer, mirrored back, is averaged with the direct one (6D entries, then Gram-Schmidt), so
  // the estimate of a mirrored photo is the mirrored estimate.
  bool mirror_average = true;
  bool Predict(const Eigen::Matrix<double, 25, 3>& keypoints, const PinholeCamera& camera, double min_confidence,
               BodyParams* estimate) const;

  int hidden() const { return hidden_; }
  int blocks() const { return static_cast<int>(blocks_.size()); }
  const std::string& license() const { return license_; }
  const std::string& provenance() const { return provenance_; }

 private:
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  struct Layer {
    Matrix w;
    Eigen::VectorXf b;
  };
  int hidden_ = 0;
  Eigen::VectorXf mean_, inv_std_;
  Layer input_, output_;
  std::vector<std::array<Layer, 2>> blocks_;
  std::string license_, provenance_;
};

}  // namespace bodyfit
