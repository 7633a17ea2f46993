// SPDX-License-Identifier: MIT
#include "bodyfit/fit/lifter.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "bodyfit/core/bytes.h"
#include "bodyfit/core/checksum.h"
#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"

#include "bodyfit/geometry/rotation.h"
#include "bodyfit/keypoints/layouts.h"
#include "bodyfit/model/skeleton.h"

namespace bodyfit {

LifterInput MakeLifterInput(const Eigen::Matrix<double, 25, 3>& keypoints, const PinholeCamera& camera,
                            double min_confidence) {
  LifterInput in;
  std::array<Eigen::Vector2d, 25> ray;
  std::array<bool, 25> seen{};
  int n = 0;
  for (int i = 0; i < 25; ++i) {
    const double c = keypoints(i, 2);
    seen[i] = std::isfinite(c) && c >= min_confidence && std::isfinite(keypoints(i, 0)) &&
              std::isfinite(keypoints(i, 1));
    if (!seen[i]) continue;
    ray[i] = {(keypoints(i, 0) - camera.cx) / camera.fx, (keypoints(i, 1) - camera.cy) / camera.fy};
    ++n;
  }
  // The centre: the mean of the confident torso points (shoulders, hips).
  const int torso[4] = {body25::kRShoulder, body25::kLShoulder, body25::kRHip, body25::kLHip};
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  int nt = 0;
  for (int i : torso)
    if (seen[i]) centre += ray[i], ++nt;
  if (nt < 3 || n < 6) return in;
  centre /= nt;
  // The scale: the root mean square distance of the confident points from the centre.
  double ss = 0;
  for (int i = 0; i < 25; ++i)
    if (seen[i]) ss += (ray[i] - centre).squaredNorm();
  const double scale = std::sqrt(ss / n);
  if (!(scale > 1e-9)) return in;
  for (int i = 0; i < 25; ++i) {
    if (!seen[i]) continue;
    const Eigen::Vector2d r = (ray[i] - centre) / scale;
    in.x[3 * i] = static_cast<float>(r.x());
    in.x[3 * i + 1] = static_cast<float>(r.y());
    in.x[3 * i + 2] = static_cast<float>(std::min(1.0, keypoints(i, 2)));
  }
  in.x[75] = static_cast<float>(centre.x());
  in.x[76] = static_cast<float>(centre.y());
  in.x[77] = static_cast<float>(std::log(scale));
  in.ok = true;
  return in;
}

std::array<float, kLifterOutputs> LifterTarget(const BodyParams& params) {
  std::array<float, kLifterOutputs> t{};
  for (int k = 0; k < kLifterRotations; ++k) {
    const double* w = params.joint_rotation(k);
    const Eigen::Matrix3d R = AngleAxisToMatrix(Eigen::Vector3d(w[0], w[1], w[2]));
    for (int c = 0; c < 2; ++c)
      for (int r = 0; r < 3; ++r) t[6 * k + 3 * c + r] = static_cast<float>(R(r, c));
  }
  return t;
}

BodyParams LifterOutputToParams(const float* output) {
  BodyParams p;
  for (int k = 0; k < kLifterRotations; ++k) {
    const float* o = output + 6 * k;
    Eigen::Vector3d a(o[0], o[1], o[2]), b(o[3], o[4], o[5]);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    if (a.norm() > 1e-12) {
      const Eigen::Vector3d x = a.normalized();
      Eigen::Vector3d y = b - x.dot(b) * x;
      if (y.norm() < 1e-12) y = x.unitOrthogonal();
      y.normalize();
      R.col(0) = x;
      R.col(1) = y;
      R.col(2) = x.cross(y);
    }
    const Eigen::Vector3d w = RotationMatrixToAngleAxis(R);
    double* dst = p.joint_rotation(k);
    dst[0] = w.x(), dst[1] = w.y(), dst[2] = w.z();
  }
  return p;
}

}  // namespace bodyfit

namespace bodyfit {
namespace {

constexpr unsigned char kLifterMagic[8] = {0x89, 'B', 'L', 'F', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr size_t kLifterFixedHeader = 24;
constexpr uint32_t kLifterFormatVersion = 1;

}  // namespace

Eigen::Matrix<double, 25, 3> MirrorKeypoints(const Eigen::Matrix<double, 25, 3>& keypoints, const PinholeCamera& camera) {
  Eigen::Matrix<double, 25, 3> m;
  for (int i = 0; i < 25; ++i) {
    m.row(i) = keypoints.row(kBody25Mirror[i]);
    m(i, 0) = 2.0 * camera.cx - keypoints(kBody25Mirror[i], 0);
  }
  return m;
}

std::array<float, kLifterOutputs> MirrorOutput(const std::array<float, kLifterOutputs>& y) {
  // A rotation R seen in the mirror x -> -x (camera and body frame alike): M R M with M = diag(-1, 1, 1),
  // on the two stored columns: entry (r, c) changes sign when exactly one of r, c is x.
  std::array<float, kLifterOutputs> m;
  for (int k = 0; k < kLifterRotations; ++k)
    for (int c = 0; c < 2; ++c)
      for (int r = 0; r < 3; ++r) {
        const float v = y[6 * kJointMirror[k] + 3 * c + r];  // rotation k: joint k (0 = global)
        m[6 * k + 3 * c + r] = ((r == 0) != (c == 0)) ? -v : v;
      }
  return m;
}

KeypointLifter KeypointLifter::Parse(const std::string& bytes, const std::string& source) {
  const std::string& s = source;
  BODYFIT_CHECK(HostIsLittleEndian()) << s << ": this build reads little-endian hosts only";
  BODYFIT_CHECK(bytes.size() >= 8 && std::memcmp(bytes.data(), kLifterMagic, 8) == 0)
      << s << ": not a bodyfit keypoint lifter file (.blf): bad magic";
  BODYFIT_CHECK(bytes.size() >= kLifterFixedHeader)
      << s << ": truncated: " << bytes.size() << " bytes, the fixed header alone has " << kLifterFixedHeader;
  const uint32_t version = ReadPod<uint32_t>(bytes, 8);
  BODYFIT_CHECK(version == kLifterFormatVersion)
      << s << ": format version " << version << ", this bodyfit reads version " << kLifterFormatVersion;
  const uint64_t header_bytes = ReadPod<uint32_t>(bytes, 12);
  BODYFIT_CHECK(header_bytes > 0 && kLifterFixedHeader + header_bytes <= bytes.size())
      << s << ": truncated: the header announces " << header_bytes << " bytes, the file has "
      << bytes.size() - kLifterFixedHeader << " after the fixed header";
  BODYFIT_CHECK(Crc32(bytes.data() + kLifterFixedHeader, header_bytes) == ReadPod<uint32_t>(bytes, 16))
      << s << ": header CRC mismatch (the file is damaged)";
  const size_t payload_offset = kLifterFixedHeader + header_bytes;
  const size_t payload_bytes = bytes.size() - payload_offset;
  BODYFIT_CHECK(Crc32(bytes.data() + payload_offset, payload_bytes) == ReadPod<uint32_t>(bytes, 20))
      << s << ": payload CRC mismatch (the file is damaged or truncated)";
  const nlohmann::json header = nlohmann::json::parse(bytes.begin() + kLifterFixedHeader,
                                                      bytes.begin() + payload_offset, nullptr, false);
  BODYFIT_CHECK(header.is_object() && header.value("format", "") == "bodyfit keypoint lifter")
      << s << ": the header is not a keypoint lifter's JSON header";
  auto number = [&](const char* key) {
    BODYFIT_CHECK(header.contains(key) && header[key].is_number_integer())
        << s << ": header \"" << key << "\" is missing or not an integer";
    return header[key].get<int64_t>();
  };
  const int64_t inputs = number("inputs"), hidden = number("hidden"), blocks = number("blocks"),
                outputs = number("outputs");
  BODYFIT_CHECK(inputs == kLifterInputs && outputs == kLifterOutputs)
      << s << ": network of " << inputs << " inputs and " << outputs << " outputs, this bodyfit needs "
      << kLifterInputs << " and " << kLifterOutputs;
  BODYFIT_CHECK(hidden >= 1 && hidden <= 8192 && blocks >= 0 && blocks <= 64)
      << s << ": hidden width " << hidden << " or block count " << blocks << " out of range";
  BODYFIT_CHECK(header.value("activation", "") == "relu") << s << ": activation is not \"relu\"";
  const uint64_t floats = 2 * inputs + hidden * inputs + hidden + blocks * 2 * (hidden * hidden + hidden) +
                          outputs * hidden + outputs;
  BODYFIT_CHECK(payload_bytes == 4 * floats)
      << s << ": payload of " << payload_bytes << " bytes, the architecture needs " << 4 * floats;
  std::vector<float> values(floats);  // an aligned copy (the payload's offset is any)
  std::memcpy(values.data(), bytes.data() + payload_offset, 4 * floats);
  for (float v : values) BODYFIT_CHECK(std::isfinite(v)) << s << ": a weight is not finite";
  const float* q = values.data();
  KeypointLifter net;
  net.hidden_ = static_cast<int>(hidden);
  net.mean_ = Eigen::Map<const Eigen::VectorXf>(q, inputs), q += inputs;
  net.inv_std_ = Eigen::Map<const Eigen::VectorXf>(q, inputs).cwiseInverse(), q += inputs;
  BODYFIT_CHECK(net.inv_std_.allFinite()) << s << ": an input scale is zero";
  auto layer = [&](int64_t out, int64_t in) {
    Layer l;
    l.w = Eigen::Map<const Matrix>(q, out, in), q += out * in;
    l.b = Eigen::Map<const Eigen::VectorXf>(q, out), q += out;
    return l;
  };
  net.input_ = layer(hidden, inputs);
  for (int64_t k = 0; k < blocks; ++k) net.blocks_.push_back({layer(hidden, hidden), layer(hidden, hidden)});
  net.output_ = layer(outputs, hidden);
  net.license_ = header.value("license", "");
  net.provenance_ = header.value("provenance", "");
  return net;
}

KeypointLifter KeypointLifter::Load(const std::string& path) {
  return Parse(ReadFileToString(path, 1ull << 30), path);
}

std::array<float, kLifterOutputs> KeypointLifter::Run(const std::array<float, kLifterInputs>& x) const {
  const Eigen::VectorXf in = (Eigen::Map<const Eigen::VectorXf>(x.data(), kLifterInputs) - mean_).cwiseProduct(inv_std_);
  Eigen::VectorXf h = (input_.w * in + input_.b).cwiseMax(0.0f);
  Eigen::VectorXf t(hidden_);
  for (const auto& b : blocks_) {
    t.noalias() = b[0].w * h;
    t = (t + b[0].b).cwiseMax(0.0f);
    h += (b[1].w * t + b[1].b).cwiseMax(0.0f);
  }
  std::array<float, kLifterOutputs> y;
  Eigen::Map<Eigen::VectorXf>(y.data(), kLifterOutputs) = output_.w * h + output_.b;
  return y;
}

bool KeypointLifter::Predict(const Eigen::Matrix<double, 25, 3>& keypoints, const PinholeCamera& camera,
                             double min_confidence, BodyParams* estimate) const {
  const LifterInput in = MakeLifterInput(keypoints, camera, min_confidence);
  if (!in.ok) return false;
  std::array<float, kLifterOutputs> y = Run(in.x);
  if (mirror_average) {
    const LifterInput m = MakeLifterInput(MirrorKeypoints(keypoints, camera), camera, min_confidence);
    if (m.ok) {
      const std::array<float, kLifterOutputs> ym = MirrorOutput(Run(m.x));
      for (int k = 0; k < kLifterOutputs; ++k) y[k] = 0.5f * (y[k] + ym[k]);
    }
  }
  *estimate = LifterOutputToParams(y.data());
  return true;
}

}  // namespace bodyfit
