// SPDX-License-Identifier: MIT
#include "bodyfit/motion/pose_set.h"

#include "bodyfit/core/bytes.h"
#include "bodyfit/core/checksum.h"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/model/skeleton.h"

namespace bodyfit {
namespace {

using nlohmann::json;

constexpr char kMagic[8] = {'B', 'F', 'P', 'O', 'S', 'E', 'S', '\0'};
constexpr size_t kPreamble = 32;

}  // namespace

const char* SplitName(Split split) {
  switch (split) {
    case Split::kTrain: return "train";
    case Split::kValidation: return "validation";
    case Split::kTest: return "test";
  }
  return "?";
}

std::string SerializePoseSet(const PoseSet& set) {
  BODYFIT_CHECK(HostIsLittleEndian()) << "pose sets are written on little-endian hosts only";
  json header;
  header["format"] = "bodyfit-pose-set";
  header["format_version"] = kPoseSetFormatVersion;
  json joints = json::array();
  for (int j = 0; j < kPoseSetJoints; ++j) joints.push_back(JointNames()[j]);
  header["joints"] = joints;
  header["quaternion_order"] = "w,x,y,z";
  header["splits"] = {"train", "validation", "test"};
  json sources = json::array();
  for (const PoseSetSource& s : set.sources)
    sources.push_back({{"name", s.name}, {"license", s.license}, {"non_commercial", s.non_commercial},
                       {"attribution", s.attribution}});
  header["sources"] = sources;
  json clips = json::array();
  for (const PoseSetClip& c : set.clips)
    clips.push_back({{"name", c.name}, {"source", c.source}, {"take", c.take}, {"split", SplitName(c.split)},
                     {"fps", c.fps}, {"frames", c.frames}});
  header["clips"] = clips;
  try {
    header["metadata"] = json::parse(set.metadata_json);
  } catch (const json::exception& e) {
    BODYFIT_CHECK(false) << "pose set metadata is not valid JSON: " << e.what();
  }
  BODYFIT_CHECK(header["metadata"].is_object()) << "pose set metadata must be a JSON object";
  const std::string text = header.dump();
  std::string out;
  out.reserve(kPreamble + text.size() + set.poses.size() * kPoseRecordBytes + 4);
  out.append(kMagic, 8);
  AppendPod<std::uint32_t>(&out, kPoseSetFormatVersion);
  AppendPod<std::uint32_t>(&out, kPoseRecordBytes);
  AppendPod<std::uint64_t>(&out, set.poses.size());
  AppendPod<std::uint64_t>(&out, text.size());
  out += text;
  for (const PoseRecord& r : set.poses) {
    AppendPod<std::uint16_t>(&out, r.source);
    AppendPod<std::uint16_t>(&out, r.flags);
    AppendPod<std::uint32_t>(&out, r.clip);
    AppendPod<std::uint32_t>(&out, r.frame);
    AppendPod<std::uint8_t>(&out, static_cast<std::uint8_t>(r.split));
    out.append(3, '\0');
    for (const auto& q : r.quaternions_wxyz)
      for (float v : q) AppendPod<float>(&out, v);
  }
  AppendPod<std::uint32_t>(&out, Crc32(out.data(), out.size()));
  return out;
}

PoseSet ParsePoseSet(const std::string& bytes, const std::string& source) {
  BODYFIT_CHECK(HostIsLittleEndian()) << source << ": pose sets are read on little-endian hosts only";
  BODYFIT_CHECK(bytes.size() >= kPreamble + 4) << source << ": too short for a pose-set file (" << bytes.size() << " bytes)";
  BODYFIT_CHECK(std::memcmp(bytes.data(), kMagic, 8) == 0) << source << ": not a bodyfit pose-set file (bad magic)";
  const std::uint32_t version = ReadPod<std::uint32_t>(bytes, 8);
  BODYFIT_CHECK(version == kPoseSetFormatVersion)
      << source << ": pose-set format version " << version << ", this build reads version " << kPoseSetFormatVersion;
  const std::uint32_t record_bytes = ReadPod<std::uint32_t>(bytes, 12);
  BODYFIT_CHECK(record_bytes == kPoseRecordBytes)
      << source << ": record size " << record_bytes << ", expected " << kPoseRecordBytes;
  const std::uint64_t n = ReadPod<std::uint64_t>(bytes, 16);
  const std::uint64_t h = ReadPod<std::uint64_t>(bytes, 24);
  BODYFIT_CHECK(h < bytes.size() && n < bytes.size() / kPoseRecordBytes + 1 &&
                kPreamble + h + n * kPoseRecordBytes + 4 == bytes.size())
      << source << ": file size " << bytes.size() << " does not match the header (" << n << " records, "
      << h << " header bytes): truncated or corrupt";
  const std::uint32_t stored_crc = ReadPod<std::uint32_t>(bytes, bytes.size() - 4);
  BODYFIT_CHECK(stored_crc == Crc32(bytes.data(), bytes.size() - 4)) << source << ": CRC mismatch: the file is corrupt";
  json header;
  try {
    header = json::parse(bytes.begin() + kPreamble, bytes.begin() + kPreamble + h);
  } catch (const json::exception& e) {
    BODYFIT_CHECK(false) << source << ": header is not valid JSON: " << e.what();
  }
  PoseSet set;
  try {
    BODYFIT_CHECK(header.value("format", "") == "bodyfit-pose-set") << source << ": header.format is not 'bodyfit-pose-set'";
    BODYFIT_CHECK(header.value("quaternion_order", "") == "w,x,y,z") << source << ": header.quaternion_order is not 'w,x,y,z'";
    const json& joints = header.at("joints");
    BODYFIT_CHECK(joints.is_array() && joints.size() == static_cast<size_t>(kPoseSetJoints))
        << source << ": header.joints: expected " << kPoseSetJoints << " names";
    for (int j = 0; j < kPoseSetJoints; ++j)
      BODYFIT_CHECK(joints[j] == JointNames()[j]) << source << ": header.joints[" << j << "] is " << joints[j].dump()
                                                  << ", expected \"" << JointNames()[j] << "\"";
    for (const json& s : header.at("sources")) {
      PoseSetSource src;
      src.name = s.at("name").get<std::string>();
      src.license = s.at("license").get<std::string>();
      src.non_commercial = s.at("non_commercial").get<bool>();
      src.attribution = s.value("attribution", "");
      set.sources.push_back(src);
    }
    const json& clips = header.at("clips");
    for (size_t i = 0; i < clips.size(); ++i) {
      const json& c = clips[i];
      PoseSetClip clip;
      clip.name = c.at("name").get<std::string>();
      clip.source = c.at("source").get<int>();
      clip.take = c.at("take").get<std::string>();
      const std::string split = c.at("split").get<std::string>();
      BODYFIT_CHECK(split == "train" || split == "validation" || split == "test")
          << source << ": header.clips[" << i << "].split: '" << split << "'";
      clip.split = split == "train" ? Split::kTrain : split == "validation" ? Split::kValidation : Split::kTest;
      clip.fps = c.at("fps").get<double>();
      clip.frames = c.at("frames").get<int>();
      BODYFIT_CHECK(clip.source >= 0 && clip.source < static_cast<int>(set.sources.size()))
          << source << ": header.clips[" << i << "].source " << clip.source << " out of range";
      set.clips.push_back(clip);
    }
    const json& metadata = header.at("metadata");
    BODYFIT_CHECK(metadata.is_object()) << source << ": header.metadata is not an object";
    set.metadata_json = metadata.dump();
  } catch (const json::exception& e) {
    BODYFIT_CHECK(false) << source << ": header: " << e.what();
  }
  set.poses.resize(n);
  size_t offset = kPreamble + h;
  for (std::uint64_t i = 0; i < n; ++i, offset += kPoseRecordBytes) {
    PoseRecord& r = set.poses[i];
    r.source = ReadPod<std::uint16_t>(bytes, offset);
    r.flags = ReadPod<std::uint16_t>(bytes, offset + 2);
    r.clip = ReadPod<std::uint32_t>(bytes, offset + 4);
    r.frame = ReadPod<std::uint32_t>(bytes, offset + 8);
    const std::uint8_t split = ReadPod<std::uint8_t>(bytes, offset + 12);
    BODYFIT_CHECK(r.clip < set.clips.size()) << source << ": pose " << i << ": clip " << r.clip << " out of range";
    BODYFIT_CHECK(r.source == set.clips[r.clip].source)
        << source << ": pose " << i << ": source " << r.source << " differs from its clip's " << set.clips[r.clip].source;
    BODYFIT_CHECK(split <= 2 && static_cast<Split>(split) == set.clips[r.clip].split)
        << source << ": pose " << i << ": split " << int(split) << " differs from its clip's";
    BODYFIT_CHECK((r.flags & ~kPoseFlagMirrored) == 0) << source << ": pose " << i << ": unknown flags " << r.flags;
    BODYFIT_CHECK(set.clips[r.clip].frames <= 0 || r.frame < static_cast<std::uint32_t>(set.clips[r.clip].frames))
        << source << ": pose " << i << ": frame " << r.frame << " beyond its clip's " << set.clips[r.clip].frames;
    r.split = static_cast<Split>(split);
    size_t q = offset + 16;
    for (int j = 0; j < kPoseSetJoints; ++j) {
      double norm2 = 0;
      for (int c = 0; c < 4; ++c, q += 4) {
        const float v = ReadPod<float>(bytes, q);
        BODYFIT_CHECK(std::isfinite(v)) << source << ": pose " << i << " joint " << JointNames()[j] << ": not finite";
        r.quaternions_wxyz[j][c] = v;
        norm2 += double(v) * v;
      }
      BODYFIT_CHECK(std::abs(std::sqrt(norm2) - 1.0) < 1e-3)
          << source << ": pose " << i << " joint " << JointNames()[j] << ": quaternion norm " << std::sqrt(norm2);
    }
  }
  return set;
}

PoseSet LoadPoseSet(const std::string& path) { return ParsePoseSet(ReadFileToString(path), path); }

void SavePoseSet(const PoseSet& set, const std::string& path) { WriteFileAtomically(path, SerializePoseSet(set)); }

Eigen::Quaterniond RecordQuaternion(const PoseRecord& record, int joint) {
  const auto& q = record.quaternions_wxyz[joint];
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);  // Eigen's constructor takes (w, x, y, z)
}

void SetRecordQuaternion(const Eigen::Quaterniond& q, int joint, PoseRecord* record) {
  record->quaternions_wxyz[joint] = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
                                     static_cast<float>(q.z())};
}

std::array<Eigen::Quaterniond, kPoseSetJoints> MirrorPose(const std::array<Eigen::Quaterniond, kPoseSetJoints>& pose) {
  std::array<Eigen::Quaterniond, kPoseSetJoints> out;
  for (int j = 0; j < kPoseSetJoints; ++j) {
    const Eigen::Quaterniond& q = pose[kJointMirror[j]];
    out[j] = Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
  }
  return out;
}

PoseRecord MirrorRecord(const PoseRecord& record) {
  PoseRecord out = record;
  out.flags ^= kPoseFlagMirrored;
  for (int j = 0; j < kPoseSetJoints; ++j) {
    const auto& q = record.quaternions_wxyz[kJointMirror[j]];
    out.quaternions_wxyz[j] = {q[0], q[1], -q[2], -q[3]};
  }
  return out;
}

}  // namespace bodyfit
