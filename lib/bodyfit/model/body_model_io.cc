// SPDX-License-Identifier: MIT
#include "bodyfit/model/body_model_io.h"

#include "bodyfit/core/bytes.h"
#include "bodyfit/core/checksum.h"

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>

#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/model/smpl_npz.h"

namespace bodyfit {
namespace {

constexpr char kMagic[8] = {'B', 'F', 'M', 'O', 'D', 'E', 'L', '\0'};
constexpr size_t kFixedHeaderSize = 24;

using json = nlohmann::json;

// Accumulates arrays into the payload and their table entries into the header.
class PayloadWriter {
 public:
  template <typename Matrix>
  void AddF32(const std::string& name, const Matrix& m) {
    std::vector<float> values;
    values.reserve(m.size());
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) values.push_back(static_cast<float>(m(r, c)));
    Add(name, "f32", m.rows(), m.cols(), values.data(), values.size() * sizeof(float));
  }
  void AddF32Vector(const std::string& name, const std::vector<double>& v) {
    std::vector<float> values(v.begin(), v.end());
    Add(name, "f32", static_cast<int64_t>(v.size()), 1, values.data(), values.size() * sizeof(float));
  }
  void AddI32Vector(const std::string& name, const std::vector<int>& v) {
    std::vector<int32_t> values(v.begin(), v.end());
    Add(name, "i32", static_cast<int64_t>(v.size()), 1, values.data(), values.size() * sizeof(int32_t));
  }
  void AddI32(const std::string& name, const RowMatrixX3i& m) {
    std::vector<int32_t> values(m.data(), m.data() + m.size());
    Add(name, "i32", m.rows(), m.cols(), values.data(), values.size() * sizeof(int32_t));
  }
  const std::string& payload() const { return payload_; }
  const json& table() const { return table_; }

 private:
  void Add(const std::string& name, const char* dtype, int64_t rows, int64_t cols, const void* data,
           size_t nbytes) {
    while (payload_.size() % 8 != 0) payload_.push_back('\0');
    table_[name] = {{"dtype", dtype}, {"shape", {rows, cols}}, {"offset", payload_.size()}, {"nbytes", nbytes}};
    payload_.append(static_cast<const char*>(data), nbytes);
  }
  std::string payload_;
  json table_ = json::object();
};

// Reads arrays back from the payload, checking every table entry against the file size.
class PayloadReader {
 public:
  PayloadReader(const std::string& bytes, size_t payload_begin, size_t payload_end, const json& table,
                const std::string& source)
      : bytes_(bytes), begin_(payload_begin), end_(payload_end), table_(table), source_(source) {}

  bool Has(const std::string& name) const { return table_.contains(name); }

  // Returns the raw entry after validating dtype, shape and bounds.
  const char* Entry(const std::string& name, const char* dtype, int64_t* rows, int64_t* cols) const {
    BODYFIT_CHECK(table_.contains(name)) << source_ << ": array '" << name << "' is missing";
    const json& e = table_.at(name);
    BODYFIT_CHECK(e.is_object() && e.value("dtype", "") == dtype && e.contains("shape") &&
                  e["shape"].is_array() && e["shape"].size() == 2 && e.contains("offset") &&
                  e.contains("nbytes"))
        << source_ << ": array '" << name << "' has a malformed table entry";
    *rows = e["shape"][0].get<int64_t>();
    *cols = e["shape"][1].get<int64_t>();
    const uint64_t offset = e["offset"].get<uint64_t>();
    const uint64_t nbytes = e["nbytes"].get<uint64_t>();
    // Below 2^31 each, rows * cols * 4 cannot wrap around (2^31 x 2^31 x 4 = 2^64 = 0 did, and
    // passed for nbytes 0 with a 2^62-element resize).
    BODYFIT_CHECK(*rows >= 0 && *cols >= 0 && *rows < (int64_t{1} << 31) && *cols < (int64_t{1} << 31) &&
                  static_cast<uint64_t>(*rows) * static_cast<uint64_t>(*cols) * 4 == nbytes)
        << source_ << ": array '" << name << "' has shape and byte count that disagree";
    BODYFIT_CHECK(offset <= end_ - begin_ && nbytes <= end_ - begin_ - offset)
        << source_ << ": array '" << name << "' lies outside the file (truncated?)";
    return bytes_.data() + begin_ + offset;
  }

  template <typename Matrix>
  void ReadF32(const std::string& name, int64_t expect_rows, int64_t expect_cols, Matrix* out) const {
    int64_t rows = 0, cols = 0;
    const char* p = Entry(name, "f32", &rows, &cols);
    BODYFIT_CHECK((expect_rows < 0 || rows == expect_rows) && (expect_cols < 0 || cols == expect_cols))
        << source_ << ": array '" << name << "' is " << rows << " x " << cols << ", expected "
        << expect_rows << " x " << expect_cols;
    out->resize(rows, cols);
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t c = 0; c < cols; ++c) {
        float v;
        std::memcpy(&v, p + 4 * (r * cols + c), 4);
        (*out)(r, c) = v;
      }
  }
  std::vector<double> ReadF32Vector(const std::string& name) const {
    int64_t rows = 0, cols = 0;
    const char* p = Entry(name, "f32", &rows, &cols);
    std::vector<double> out(rows * cols);
    for (size_t i = 0; i < out.size(); ++i) {
      float v;
      std::memcpy(&v, p + 4 * i, 4);
      out[i] = v;
    }
    return out;
  }
  std::vector<int> ReadI32Vector(const std::string& name, int64_t* rows, int64_t* cols) const {
    const char* p = Entry(name, "i32", rows, cols);
    std::vector<int> out((*rows) * (*cols));
    for (size_t i = 0; i < out.size(); ++i) {
      int32_t v;
      std::memcpy(&v, p + 4 * i, 4);
      out[i] = v;
    }
    return out;
  }

 private:
  const std::string& bytes_;
  size_t begin_, end_;
  const json& table_;
  const std::string& source_;
};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string SerializeBodyModel(const BodyModel& model) {
  model.Validate(model.id.empty() ? "<model>" : model.id);
  PayloadWriter payload;
  payload.AddF32("v_template", model.v_template);
  payload.AddI32("faces", model.faces);
  payload.AddF32("shapedirs", model.shapedirs);
  payload.AddF32("j_template", model.j_template);
  payload.AddF32("j_shapedirs", model.j_shapedirs);
  if (model.has_posedirs()) payload.AddF32("posedirs", model.posedirs);
  payload.AddI32Vector("lbs_offsets", model.lbs_offsets);
  payload.AddI32Vector("lbs_joints", model.lbs_joints);
  payload.AddF32Vector("lbs_weights", model.lbs_weights);

  json header;
  header["format"] = "bodyfit-model";
  header["format_version"] = kBodyModelFormatVersion;
  header["id"] = model.id;
  header["description"] = model.description;
  header["license"] = model.license;
  header["provenance"] = model.provenance;
  header["joint_names"] = JointNames();
  header["parents"] = kJointParents;
  json keypoints = json::array();
  for (const SurfaceKeypoint& kp : model.keypoints) {
    json vertices = json::array(), weights = json::array();
    for (const auto& [v, w] : kp.vertex_weights) {
      vertices.push_back(v);
      weights.push_back(w);
    }
    keypoints.push_back({{"name", kp.name}, {"vertices", vertices}, {"weights", weights}});
  }
  header["keypoints"] = keypoints;
  header["arrays"] = payload.table();
  const std::string header_text = header.dump();

  std::string out(kMagic, sizeof(kMagic));
  AppendPod<uint32_t>(&out, kBodyModelFormatVersion);
  AppendPod<uint32_t>(&out, 0);
  AppendPod<uint64_t>(&out, header_text.size());
  out += header_text;
  out += payload.payload();
  AppendPod<uint32_t>(&out, Crc32(out.data(), out.size()));
  return out;
}

BodyModel ParseBodyModel(const std::string& bytes, const std::string& source) {
  BODYFIT_CHECK(bytes.size() >= kFixedHeaderSize + 4 && std::memcmp(bytes.data(), kMagic, 8) == 0)
      << source << ": not a bodyfit model file (bad magic)";
  const uint32_t version = ReadPod<uint32_t>(bytes, 8);
  BODYFIT_CHECK(version == kBodyModelFormatVersion)
      << source << ": unsupported model format version " << version << " (this build reads "
      << kBodyModelFormatVersion << ")";
  const uint64_t header_size = ReadPod<uint64_t>(bytes, 16);
  BODYFIT_CHECK(header_size <= bytes.size() - kFixedHeaderSize - 4)
      << source << ": file is truncated (header runs past the end)";
  const uint32_t stored_crc = ReadPod<uint32_t>(bytes, bytes.size() - 4);
  BODYFIT_CHECK(Crc32(bytes.data(), bytes.size() - 4) == stored_crc)
      << source << ": checksum mismatch (file is truncated or corrupt)";

  json header;
  try {
    header = json::parse(bytes.begin() + kFixedHeaderSize, bytes.begin() + kFixedHeaderSize + header_size);
  } catch (const json::exception& e) {
    BODYFIT_CHECK(false) << source << ": malformed model header (" << e.what() << ")";
  }
  BodyModel model;
  try {
    BODYFIT_CHECK(header.value("format", "") == "bodyfit-model") << source << ": header is not a bodyfit model";
    BODYFIT_CHECK(header.at("parents").get<std::vector<int>>() ==
                  std::vector<int>(kJointParents.begin(), kJointParents.end()))
        << source << ": parent table differs from the SMPL 24-joint layout";
    model.id = header.value("id", "");
    model.description = header.value("description", "");
    model.license = header.value("license", "");
    model.provenance = header.value("provenance", "");
    for (const json& k : header.at("keypoints")) {
      SurfaceKeypoint kp;
      kp.name = k.at("name").get<std::string>();
      const auto vertices = k.at("vertices").get<std::vector<int>>();
      const auto weights = k.at("weights").get<std::vector<double>>();
      BODYFIT_CHECK(vertices.size() == weights.size())
          << source << ": surface keypoint '" << kp.name << "' has mismatched vertices and weights";
      for (size_t i = 0; i < vertices.size(); ++i) kp.vertex_weights.emplace_back(vertices[i], weights[i]);
      model.keypoints.push_back(std::move(kp));
    }
    const json& table = header.at("arrays");
    BODYFIT_CHECK(table.is_object()) << source << ": header has no array table";
    const PayloadReader reader(bytes, kFixedHeaderSize + header_size, bytes.size() - 4, table, source);
    reader.ReadF32("v_template", -1, 3, &model.v_template);
    const int64_t V = model.v_template.rows();
    {
      int64_t rows = 0, cols = 0;
      const std::vector<int> f = reader.ReadI32Vector("faces", &rows, &cols);
      BODYFIT_CHECK(cols == 3) << source << ": faces must have 3 columns";
      model.faces = Eigen::Map<const RowMatrixX3i>(f.data(), rows, 3);
    }
    reader.ReadF32("shapedirs", 3 * V, -1, &model.shapedirs);
    reader.ReadF32("j_template", kNumJoints, 3, &model.j_template);
    reader.ReadF32("j_shapedirs", 3 * kNumJoints, model.shapedirs.cols(), &model.j_shapedirs);
    if (reader.Has("posedirs")) reader.ReadF32("posedirs", 3 * V, kNumPoseBlendFeatures, &model.posedirs);
    int64_t rows = 0, cols = 0;
    model.lbs_offsets = reader.ReadI32Vector("lbs_offsets", &rows, &cols);
    model.lbs_joints = reader.ReadI32Vector("lbs_joints", &rows, &cols);
    model.lbs_weights = reader.ReadF32Vector("lbs_weights");
  } catch (const json::exception& e) {
    BODYFIT_CHECK(false) << source << ": malformed model header (" << e.what() << ")";
  }
  model.Validate(source);
  model.ComputeDerivedData();
  return model;
}

BodyModel LoadBodyModel(const std::string& path) {
  BodyModel model = EndsWith(path, ".npz") ? LoadSmplNpz(path) : ParseBodyModel(ReadFileToString(path), path);
  model.ComputeDerivedData();
  return model;
}

void SaveBodyModel(const BodyModel& model, const std::string& path) {
  WriteFileAtomically(path, SerializeBodyModel(model));
}

}  // namespace bodyfit
