// SPDX-License-Identifier: MIT
// Tests for the .npz reader and the SMPL-family loader on small synthetic model files written
// here with libzip in the smplx key layout (stored and deflate-compressed), and on damaged ones.
#include "bodyfit/model/smpl_npz.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <zip.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bodyfit/core/error.h"
#include "bodyfit/model/npy.h"
#include "testing/npz_writer.h"

namespace bodyfit {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// ---- writing .npy / .npz (tests/testing/npz_writer.h) ------------------------------------------

using bodyfit::testing::Members;
using bodyfit::testing::Npy;
using bodyfit::testing::NpyRaw;
using bodyfit::testing::WriteNpz;

std::string& Member(Members& members, const std::string& name) {
  for (auto& member : members) {
    if (member.first == name) return member.second;
  }
  throw std::runtime_error("test bug: no member " + name);
}

void RemoveMember(Members& members, const std::string& name) {
  members.erase(std::remove_if(members.begin(), members.end(),
                               [&](const auto& member) { return member.first == name; }),
                members.end());
}

// ---- synthetic models ---------------------------------------------------------------------------

// Parent tables of the smplx package's model files, written out here as independent truth.
std::vector<int64_t> FileParents(int num_joints) {
  const std::vector<int64_t> body = {-1, 0, 0, 0, 1,  2,  3,  4,  5,  6,  7,
                                     8,  9, 9, 9, 12, 13, 14, 16, 17, 18, 19};
  std::vector<int64_t> parents = body;
  if (num_joints == 24) {
    parents.insert(parents.end(), {20, 21});
  } else if (num_joints == 52) {
    parents.insert(parents.end(), {20, 22, 23, 20, 25, 26, 20, 28, 29, 20, 31, 32, 20, 34, 35,
                                   21, 37, 38, 21, 40, 41, 21, 43, 44, 21, 46, 47, 21, 49, 50});
  } else if (num_joints == 55) {
    parents.insert(parents.end(),
                   {15, 15, 15, 20, 25, 26, 20, 28, 29, 20, 31, 32, 20, 34, 35, 20, 37,
                    38, 21, 40, 41, 21, 43, 44, 21, 46, 47, 21, 49, 50, 21, 52, 53});
  } else {
    for (int j = 22; j < num_joints; ++j) parents.push_back(j - 1);
  }
  return parents;
}

// Our joint that receives the skin weight of file joint j (the documented folding).
int FoldedJoint(int num_joints, int j) {
  if (num_joints == 24 || j < 22) return j;
  if (num_joints == 52) return j < 37 ? 22 : 23;
  if (j < 25) return 15;  // SMPL-X jaw and eyes -> head
  return j < 40 ? 22 : 23;
}

struct SyntheticModel {
  int num_vertices = 30;
  int num_joints = 24;
  int num_shape = 10;
  bool with_posedirs = true;
  std::vector<double> v_template;   // V x 3
  std::vector<double> shapedirs;    // V x 3 x S
  std::vector<double> posedirs;     // V x 3 x 9(J-1)
  std::vector<double> j_regressor;  // J x V
  std::vector<double> weights;      // V x J
  std::vector<int64_t> parents;     // J
  std::vector<uint32_t> faces;      // F x 3

  int num_pose() const { return 9 * (num_joints - 1); }
  int num_faces() const { return num_vertices - 2; }
};

SyntheticModel MakeModel(int num_joints, int num_vertices = 30, int num_shape = 10,
                         bool with_posedirs = true) {
  SyntheticModel m;
  m.num_vertices = num_vertices;
  m.num_joints = num_joints;
  m.num_shape = num_shape;
  m.with_posedirs = with_posedirs;
  const size_t V = static_cast<size_t>(num_vertices), J = static_cast<size_t>(num_joints);
  for (size_t i = 0; i < 3 * V; ++i) m.v_template.push_back(0.5 * std::sin(0.7 * i) + 0.01 * i);
  for (size_t i = 0; i < 3 * V * num_shape; ++i)
    m.shapedirs.push_back(0.01 * std::cos(0.13 * i + 0.2));
  if (with_posedirs) {
    for (size_t i = 0; i < 3 * V * m.num_pose(); ++i)
      m.posedirs.push_back(0.001 * std::sin(0.37 * i + 1.0));
  }
  m.j_regressor.assign(J * V, 0.0);
  for (size_t j = 0; j < J; ++j) {
    m.j_regressor[j * V + j % V] += 0.5;
    m.j_regressor[j * V + (5 * j + 1) % V] += 0.3;
    m.j_regressor[j * V + (11 * j + 2) % V] += 0.2;
  }
  // Dyadic weights so rows sum to exactly 1; joints spread over the whole table, fingers included.
  m.weights.assign(V * J, 0.0);
  for (size_t v = 0; v < V; ++v) {
    m.weights[v * J + v % J] += 0.5;
    m.weights[v * J + (7 * v + 3) % J] += 0.25;
    m.weights[v * J + (13 * v + 30) % J] += 0.25;
  }
  m.parents = FileParents(num_joints);
  for (int f = 0; f < m.num_faces(); ++f) {
    m.faces.insert(m.faces.end(), {static_cast<uint32_t>(f), static_cast<uint32_t>(f + 1),
                                   static_cast<uint32_t>(f + 2)});
  }
  return m;
}

struct WriteOptions {
  bool uint32_kintree = false;  // kintree_table as <u4 with root 2^32-1 (else <i8 with root -1)
  bool int32_faces = false;     // f as <i4 (else <u4)
  bool fortran_posedirs = false;
};

// The members of an smplx-style .npz, including unneeded keys holding strings and pickles.
Members ModelMembers(const SyntheticModel& m, const WriteOptions& options = {}) {
  const size_t V = static_cast<size_t>(m.num_vertices), J = static_cast<size_t>(m.num_joints);
  Members members;
  members.emplace_back("v_template", Npy("<f8", {V, 3}, m.v_template));
  members.emplace_back("f", options.int32_faces
                                ? Npy("<i4", {m.faces.size() / 3, 3},
                                      std::vector<int32_t>(m.faces.begin(), m.faces.end()))
                                : Npy("<u4", {m.faces.size() / 3, 3}, m.faces));
  members.emplace_back("shapedirs",
                       Npy("<f8", {V, 3, static_cast<size_t>(m.num_shape)}, m.shapedirs));
  if (m.with_posedirs) {
    members.emplace_back("posedirs", Npy("<f8", {V, 3, static_cast<size_t>(m.num_pose())},
                                         m.posedirs, options.fortran_posedirs));
  }
  members.emplace_back("J_regressor", Npy("<f8", {J, V}, m.j_regressor));
  members.emplace_back("weights", Npy("<f8", {V, J}, m.weights));
  if (options.uint32_kintree) {
    std::vector<uint32_t> table(2 * J);
    for (size_t j = 0; j < J; ++j) {
      table[j] = m.parents[j] < 0 ? 4294967295u : static_cast<uint32_t>(m.parents[j]);
      table[J + j] = static_cast<uint32_t>(j);
    }
    members.emplace_back("kintree_table", Npy("<u4", {2, J}, table));
  } else {
    std::vector<int64_t> table(2 * J);
    for (size_t j = 0; j < J; ++j) {
      table[j] = m.parents[j];
      table[J + j] = static_cast<int64_t>(j);
    }
    members.emplace_back("kintree_table", Npy("<i8", {2, J}, table));
  }
  // Keys the loader must ignore: joints at the template, a unicode string, a pickled object.
  members.emplace_back("J", Npy("<f8", {J, 3}, std::vector<double>(3 * J, 0.1)));
  members.emplace_back("bs_style", NpyRaw("<U3", {}, std::string("l\0\0\0b\0\0\0s\0\0\0", 12)));
  members.emplace_back("joint2num", NpyRaw("|O", {}, "\x80\x02}q\x00."));
  return members;
}

// Dense V x 24 weights from the CSR arrays.
std::vector<double> DenseWeights(const BodyModel& model) {
  std::vector<double> dense(static_cast<size_t>(model.num_vertices()) * kNumJoints, 0.0);
  for (int v = 0; v < model.num_vertices(); ++v) {
    for (int k = model.lbs_offsets[v]; k < model.lbs_offsets[v + 1]; ++k) {
      dense[static_cast<size_t>(v) * kNumJoints + model.lbs_joints[k]] += model.lbs_weights[k];
    }
  }
  return dense;
}

class SmplNpzTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string dir = ::testing::TempDir() + "bodyfit_smpl_npz_test_XXXXXX";
    ASSERT_NE(::mkdtemp(&dir[0]), nullptr);
    dir_ = dir;
  }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  std::string Write(const std::string& relative_path, const Members& members,
                    bool deflate = false) {
    const std::string path = dir_ + "/" + relative_path;
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    WriteNpz(path, members, deflate);
    return path;
  }

  // Expects LoadSmplNpz to throw Error naming the file and containing `needle`.
  void ExpectLoadError(const std::string& path, const std::string& needle) {
    try {
      LoadSmplNpz(path);
      ADD_FAILURE() << "no error for " << path << "; expected one containing '" << needle << "'";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path));
      EXPECT_THAT(e.what(), HasSubstr(needle));
    }
  }

  // Checks everything that is copied or computed independently of the joint folding.
  void ExpectMatchesFile(const BodyModel& model, const SyntheticModel& m, int expected_betas) {
    const int V = m.num_vertices;
    ASSERT_EQ(model.num_vertices(), V);
    for (int v = 0; v < V; ++v) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(model.v_template(v, c), m.v_template[3 * v + c]);
    }
    ASSERT_EQ(model.num_faces(), m.num_faces());
    for (int f = 0; f < m.num_faces(); ++f) {
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(model.faces(f, c), static_cast<int>(m.faces[3 * f + c]));
    }
    ASSERT_EQ(model.num_betas(), expected_betas);
    ASSERT_EQ(model.shapedirs.rows(), 3 * V);
    for (int v = 0; v < V; ++v) {
      for (int c = 0; c < 3; ++c) {
        for (int b = 0; b < expected_betas; ++b) {
          ASSERT_EQ(model.shapedirs(3 * v + c, b), m.shapedirs[(3 * v + c) * m.num_shape + b]);
        }
      }
    }
    // Weight rows sum to 1.
    for (int v = 0; v < V; ++v) {
      double sum = 0.0;
      for (int k = model.lbs_offsets[v]; k < model.lbs_offsets[v + 1]; ++k)
        sum += model.lbs_weights[k];
      EXPECT_NEAR(sum, 1.0, 1e-12) << "vertex " << v;
    }
    EXPECT_EQ(model.license,
              "SMPL-family model file supplied by the user (its own licence applies)");
  }

  // j_template and j_shapedirs are the regressor rows `rows` (one per our joint) applied to
  // v_template and the kept shape directions.
  void ExpectJointsRegressed(const BodyModel& model, const SyntheticModel& m,
                             const std::vector<int>& rows) {
    const int V = m.num_vertices;
    ASSERT_EQ(model.j_template.rows(), kNumJoints);
    ASSERT_EQ(model.j_shapedirs.rows(), 3 * kNumJoints);
    ASSERT_EQ(model.j_shapedirs.cols(), model.num_betas());
    for (int j = 0; j < kNumJoints; ++j) {
      for (int c = 0; c < 3; ++c) {
        double expected = 0.0;
        for (int v = 0; v < V; ++v)
          expected += m.j_regressor[rows[j] * V + v] * m.v_template[3 * v + c];
        EXPECT_NEAR(model.j_template(j, c), expected, 1e-14) << "joint " << j;
        for (int b = 0; b < model.num_betas(); ++b) {
          double expected_dir = 0.0;
          for (int v = 0; v < V; ++v) {
            expected_dir +=
                m.j_regressor[rows[j] * V + v] * m.shapedirs[(3 * v + c) * m.num_shape + b];
          }
          EXPECT_NEAR(model.j_shapedirs(3 * j + c, b), expected_dir, 1e-15) << "joint " << j;
        }
      }
    }
  }

  void ExpectFoldedWeights(const BodyModel& model, const SyntheticModel& m) {
    const size_t V = static_cast<size_t>(m.num_vertices), J = static_cast<size_t>(m.num_joints);
    std::vector<double> expected(V * kNumJoints, 0.0);
    for (size_t v = 0; v < V; ++v) {
      for (size_t j = 0; j < J; ++j) {
        expected[v * kNumJoints + FoldedJoint(m.num_joints, static_cast<int>(j))] +=
            m.weights[v * J + j];
      }
    }
    const std::vector<double> dense = DenseWeights(model);
    for (size_t i = 0; i < dense.size(); ++i) {
      EXPECT_EQ(dense[i], expected[i])
          << "vertex " << i / kNumJoints << " joint " << i % kNumJoints;
    }
  }

  std::string dir_;
};

std::vector<int> IdentityRows() {
  std::vector<int> rows(kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) rows[j] = j;
  return rows;
}

// ---- NpzFile ----------------------------------------------------------------------------------

TEST_F(SmplNpzTest, NpzFileListsKeysAndReadsStoredAndCompressedMembers) {
  const Members members = {{"a", Npy<double>("<f8", {2, 2}, {1, 2, 3, 4})},
                           {"b", Npy<int32_t>("<i4", {3}, {-1, 0, 1}, true)}};
  for (const bool deflate : {false, true}) {
    SCOPED_TRACE(deflate);
    const std::string path = Write(deflate ? "c.npz" : "s.npz", members, deflate);
    const NpzFile npz(path);
    EXPECT_THAT(npz.keys(), ElementsAre("a", "b"));
    EXPECT_TRUE(npz.Contains("a"));
    EXPECT_FALSE(npz.Contains("a.npy"));
    EXPECT_THAT(npz.Read("a").data, ElementsAre(1, 2, 3, 4));
    EXPECT_THAT(npz.Read("b").data, ElementsAre(-1, 0, 1));
    const auto all = ReadNpz(path);
    ASSERT_EQ(all.size(), 2u);
    EXPECT_THAT(all.at("a").shape, ElementsAre(2u, 2u));
    try {
      npz.Read("c");
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path));
      EXPECT_THAT(e.what(), HasSubstr("'c'"));
    }
  }
}

TEST_F(SmplNpzTest, NpzFileRejectsNonZipAndMissingFiles) {
  const std::string text = dir_ + "/text.npz";
  std::ofstream(text) << "this is not a zip archive\n";
  try {
    NpzFile npz(text);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(text));
    EXPECT_THAT(e.what(), HasSubstr("not a zip archive"));
  }
  EXPECT_THROW(NpzFile(dir_ + "/missing.npz"), Error);
}

TEST_F(SmplNpzTest, ObjectMemberIsOnlyAnErrorWhenRead) {
  const std::string path = Write("SMPL_NEUTRAL.npz", ModelMembers(MakeModel(24)));
  const NpzFile npz(path);
  try {
    npz.Read("joint2num");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("joint2num"));
    EXPECT_THAT(e.what(), HasSubstr("object array"));
  }
  EXPECT_THROW(ReadNpz(path), Error);  // reads every member
  EXPECT_NO_THROW(LoadSmplNpz(path));  // reads only what it needs
}

// Found while writing fuzz/fuzz_smpl_npz, reproduced with it under -malloc_limit_mb=100
// (fuzz/corpus/smpl_npz/crash_member_size_256mb.npz): a directory entry announcing a 256 MB member
// in a 3 KB archive got a 256 MB buffer before the read found the lie. A
// size that the compressed bytes cannot hold (stored: more than them; deflate: more than 1032 times
// them) is now an error before anything is allocated.
TEST_F(SmplNpzTest, FuzzRegressionOversizedDirectoryEntryIsRejectedBeforeAllocating) {
  const Members members = {{"a", Npy<double>("<f8", {16, 16}, std::vector<double>(256, 0.0))},
                           {"b", Npy<int32_t>("<i4", {3}, {-1, 0, 1})}};
  for (const bool deflate : {false, true}) {
    SCOPED_TRACE(deflate);
    const std::string path = Write(deflate ? "big_c.npz" : "big_s.npz", members, deflate);
    std::string bytes;
    {
      std::ifstream in(path, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const auto get32 = [&](size_t at) {
      uint32_t v = 0;
      for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(bytes[at + i]);
      return v;
    };
    const auto put32 = [&](size_t at, uint32_t v) {
      for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
    };
    const size_t eocd = bytes.rfind(std::string("PK\x05\x06", 4));
    ASSERT_NE(eocd, std::string::npos);
    const size_t central = get32(eocd + 16);  // first entry: member "a.npy"
    ASSERT_EQ(get32(central), 0x02014b50u);
    put32(central + 24, 0x0ffffff0u);              // uncompressed size, central directory
    put32(get32(central + 42) + 22, 0x0ffffff0u);  // and local header
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    const NpzFile npz(path);
    try {
      npz.Read("a");
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path + ": key 'a': the directory says the member has 268435440 bytes"));
      EXPECT_THAT(e.what(), HasSubstr(deflate ? "deflate-compressed bytes can hold" : "stored bytes can hold"));
    }
    EXPECT_THAT(npz.Read("b").data, ElementsAre(-1, 0, 1));
  }
}

// ---- SMPL ---------------------------------------------------------------------------------------

TEST_F(SmplNpzTest, LoadsStoredSmplFile) {
  const SyntheticModel m = MakeModel(24);
  const std::string path = Write("SMPL_NEUTRAL.npz", ModelMembers(m));
  const BodyModel model = LoadSmplNpz(path);
  EXPECT_EQ(model.id, "smpl-neutral");
  ExpectMatchesFile(model, m, 10);
  ExpectJointsRegressed(model, m, IdentityRows());
  ExpectFoldedWeights(model, m);
  // posedirs: row 3v+c, column p = file [v, c, p], all 207 columns.
  ASSERT_TRUE(model.has_posedirs());
  ASSERT_EQ(model.posedirs.rows(), 3 * m.num_vertices);
  ASSERT_EQ(model.posedirs.cols(), kNumPoseBlendFeatures);
  for (int r = 0; r < 3 * m.num_vertices; ++r) {
    for (int p = 0; p < kNumPoseBlendFeatures; ++p) {
      ASSERT_EQ(model.posedirs(r, p), m.posedirs[r * m.num_pose() + p]);
    }
  }
  EXPECT_TRUE(model.keypoints.empty());  // 30 vertices: no smplx vertex ids apply
}

TEST_F(SmplNpzTest, LoadsCompressedSmplFileWithOtherDtypesAndFortranOrder) {
  const SyntheticModel m = MakeModel(24);
  WriteOptions options;
  options.uint32_kintree = true;
  options.int32_faces = true;
  options.fortran_posedirs = true;
  const std::string compressed =
      Write("SMPL_FEMALE.npz", ModelMembers(m, options), /*deflate=*/true);
  const std::string stored = Write("model.npz", ModelMembers(m));
  const BodyModel a = LoadSmplNpz(compressed);
  const BodyModel b = LoadSmplNpz(stored);
  EXPECT_EQ(a.id, "smpl-female");
  EXPECT_EQ(b.id, "smpl");  // no gender in the name
  ExpectMatchesFile(a, m, 10);
  EXPECT_EQ(a.posedirs, b.posedirs);
  EXPECT_EQ(a.j_template, b.j_template);
  EXPECT_EQ(a.j_shapedirs, b.j_shapedirs);
  EXPECT_EQ(a.lbs_offsets, b.lbs_offsets);
  EXPECT_EQ(a.lbs_joints, b.lbs_joints);
  EXPECT_EQ(a.lbs_weights, b.lbs_weights);
}

TEST_F(SmplNpzTest, ShapeComponentLimits) {
  const SyntheticModel m = MakeModel(24, 30, 300);
  const std::string path = Write("smpl/SMPL_MALE.npz", ModelMembers(m), true);
  EXPECT_EQ(LoadSmplNpz(path).num_betas(), 300);
  SmplNpzOptions options;
  options.max_betas = 4;
  const BodyModel model = LoadSmplNpz(path, options);
  EXPECT_EQ(model.id, "smpl-male");
  ExpectMatchesFile(model, m, 4);
  ExpectJointsRegressed(model, m, IdentityRows());
  options.max_betas = -1;
  EXPECT_THROW(LoadSmplNpz(path, options), Error);
}

TEST_F(SmplNpzTest, PosedirsAreOptional) {
  const SyntheticModel m = MakeModel(24, 30, 10, /*with_posedirs=*/false);
  const BodyModel model =
      LoadSmplNpz(Write("basicModel_f_lbs_10_207_0_v1.0.0.npz", ModelMembers(m)));
  EXPECT_EQ(model.id, "smpl-female");  // the original release's naming
  EXPECT_FALSE(model.has_posedirs());
  ExpectMatchesFile(model, m, 10);
  ExpectJointsRegressed(model, m, IdentityRows());
}

// ---- SMPL+H and SMPL-X folding ----------------------------------------------------------------

TEST_F(SmplNpzTest, SmplhFoldsFingersIntoHands) {
  const SyntheticModel m = MakeModel(52, 60, 16);
  const std::string path = Write("smplh/male/model.npz", ModelMembers(m), true);
  const BodyModel model = LoadSmplNpz(path);
  EXPECT_EQ(model.id, "smplh-male");  // gender from the folder name
  ExpectMatchesFile(model, m, 16);
  std::vector<int> rows = IdentityRows();
  rows[kLeftHand] = 25;   // left_middle1
  rows[kRightHand] = 40;  // right_middle1
  ExpectJointsRegressed(model, m, rows);
  ExpectFoldedWeights(model, m);
  // The fixture does put weight on fingers of both hands, so the fold is exercised.
  double left_fingers = 0.0, right_fingers = 0.0;
  for (int v = 0; v < m.num_vertices; ++v) {
    for (int j = 22; j < 37; ++j) left_fingers += m.weights[v * 52 + j];
    for (int j = 37; j < 52; ++j) right_fingers += m.weights[v * 52 + j];
  }
  EXPECT_GT(left_fingers, 0.0);
  EXPECT_GT(right_fingers, 0.0);
  // posedirs: body joints 1..21 copied, the two hand joints' 18 columns zero.
  ASSERT_EQ(model.posedirs.cols(), kNumPoseBlendFeatures);
  for (int r = 0; r < 3 * m.num_vertices; ++r) {
    for (int p = 0; p < 189; ++p) ASSERT_EQ(model.posedirs(r, p), m.posedirs[r * m.num_pose() + p]);
    for (int p = 189; p < kNumPoseBlendFeatures; ++p) ASSERT_EQ(model.posedirs(r, p), 0.0);
  }
}

TEST_F(SmplNpzTest, SmplxFoldsJawEyesIntoHeadAndFingersIntoHands) {
  const SyntheticModel m = MakeModel(55, 60, 400);
  const std::string path = Write("SMPLX_NEUTRAL.npz", ModelMembers(m), true);
  const BodyModel model = LoadSmplNpz(path);
  EXPECT_EQ(model.id, "smplx-neutral");
  ExpectMatchesFile(model, m, 300);  // 300 shape + 100 expression: expression dropped
  std::vector<int> rows = IdentityRows();
  rows[kLeftHand] = 28;   // left_middle1
  rows[kRightHand] = 43;  // right_middle1
  ExpectJointsRegressed(model, m, rows);
  ExpectFoldedWeights(model, m);
  double face = 0.0;
  for (int v = 0; v < m.num_vertices; ++v) {
    for (int j = 22; j < 25; ++j) face += m.weights[v * 55 + j];
  }
  EXPECT_GT(face, 0.0);
  for (int r = 0; r < 3 * m.num_vertices; ++r) {
    for (int p = 0; p < 189; ++p) ASSERT_EQ(model.posedirs(r, p), m.posedirs[r * m.num_pose() + p]);
    for (int p = 189; p < kNumPoseBlendFeatures; ++p) ASSERT_EQ(model.posedirs(r, p), 0.0);
  }
}

TEST_F(SmplNpzTest, SmplxWith10Shape10ExpressionKeeps10) {
  const SyntheticModel m = MakeModel(55, 60, 20);
  const BodyModel model = LoadSmplNpz(Write("SMPLX_FEMALE.npz", ModelMembers(m)));
  EXPECT_EQ(model.id, "smplx-female");
  ExpectMatchesFile(model, m, 10);
}

// ---- surface keypoints --------------------------------------------------------------------------

TEST_F(SmplNpzTest, AddsBody25SurfaceKeypointsForRealVertexCounts) {
  const std::vector<std::string> names = {"Nose",    "REye",      "LEye",      "REar",
                                          "LEar",    "LBigToe",   "LSmallToe", "LHeel",
                                          "RBigToe", "RSmallToe", "RHeel"};
  const std::vector<int> smpl_ids = {332,  6260, 2800, 4071, 583, 3216,
                                     3226, 3387, 6617, 6624, 6787};
  const std::vector<int> smplx_ids = {9120, 9929, 9448, 616, 6, 5770, 5780, 8846, 8463, 8474, 8635};
  struct Case {
    int joints, vertices;
    const std::vector<int>* ids;
  };
  for (const Case& c : {Case{24, 6890, &smpl_ids}, Case{55, 10475, &smplx_ids}}) {
    SCOPED_TRACE(c.vertices);
    const SyntheticModel m = MakeModel(c.joints, c.vertices, 1, /*with_posedirs=*/false);
    const BodyModel model =
        LoadSmplNpz(Write("big" + std::to_string(c.joints) + ".npz", ModelMembers(m), true));
    ASSERT_EQ(model.num_keypoints(), 11);
    for (size_t k = 0; k < names.size(); ++k) {
      EXPECT_EQ(model.keypoints[k].name, names[k]);
      ASSERT_EQ(model.keypoints[k].vertex_weights.size(), 1u);
      EXPECT_EQ(model.keypoints[k].vertex_weights[0].first, (*c.ids)[k]);
      EXPECT_EQ(model.keypoints[k].vertex_weights[0].second, 1.0);
    }
  }
}

// ---- bad files ----------------------------------------------------------------------------------

TEST_F(SmplNpzTest, RejectsFilesThatAreNotModels) {
  const std::string text = dir_ + "/SMPL_NEUTRAL.npz";
  std::ofstream(text) << "not a zip\n";
  ExpectLoadError(text, "not a zip archive");
  ExpectLoadError(dir_ + "/missing.npz", "cannot open");
  const std::string other = Write("other.npz", {{"x", Npy<double>("<f8", {1}, {1.0})}});
  ExpectLoadError(other, "missing required key 'kintree_table'");
}

TEST_F(SmplNpzTest, RejectsMissingRequiredKeys) {
  for (const char* key :
       {"v_template", "f", "shapedirs", "J_regressor", "weights", "kintree_table"}) {
    SCOPED_TRACE(key);
    Members members = ModelMembers(MakeModel(24));
    RemoveMember(members, key);
    ExpectLoadError(Write(std::string("no_") + key + ".npz", members),
                    std::string("missing required key '") + key);
  }
}

TEST_F(SmplNpzTest, RejectsTruncatedMembers) {
  for (const bool deflate : {false, true}) {
    Members members = ModelMembers(MakeModel(24));
    std::string& shapedirs = Member(members, "shapedirs");
    shapedirs.resize(shapedirs.size() - 100);
    ExpectLoadError(Write(deflate ? "trunc_c.npz" : "trunc_s.npz", members, deflate),
                    "key 'shapedirs': truncated data");
  }
  Members members = ModelMembers(MakeModel(24));
  Member(members, "weights").resize(40);  // cut inside the header
  ExpectLoadError(Write("trunc_header.npz", members), "key 'weights': truncated .npy header");
}

TEST_F(SmplNpzTest, RejectsCorruptCompressedData) {
  const std::string path = Write("corrupt.npz", ModelMembers(MakeModel(24)), true);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // Damage the compressed bytes of v_template, just after its local header.
  const size_t name = bytes.find("v_template.npy");
  ASSERT_NE(name, std::string::npos);
  for (size_t i = name + 40; i < name + 80; ++i) bytes[i] = static_cast<char>(bytes[i] ^ 0x5a);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  ExpectLoadError(path, "v_template");
}

TEST_F(SmplNpzTest, RejectsWrongShapes) {
  const SyntheticModel m = MakeModel(24);
  struct Case {
    const char* key;
    std::string bytes;
  };
  const std::vector<Case> cases = {
      {"v_template", Npy("<f8", {30, 2}, std::vector<double>(60, 0.0))},
      {"f", Npy("<u4", {10, 4}, std::vector<uint32_t>(40, 0))},
      {"shapedirs", Npy("<f8", {29, 3, 10}, std::vector<double>(870, 0.0))},
      {"posedirs", Npy("<f8", {30, 3, 200}, std::vector<double>(18000, 0.0))},
      {"J_regressor", Npy("<f8", {24, 31}, std::vector<double>(24 * 31, 0.0))},
      {"weights", Npy("<f8", {30, 23}, std::vector<double>(30 * 23, 0.0))},
      {"kintree_table", Npy("<i8", {24}, std::vector<int64_t>(24, 0))},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key);
    Members members = ModelMembers(m);
    Member(members, c.key) = c.bytes;
    ExpectLoadError(Write(std::string("shape_") + c.key + ".npz", members),
                    std::string("key '") + c.key + "': shape");
  }
}

TEST_F(SmplNpzTest, RejectsNonFiniteValues) {
  for (const char* key : {"v_template", "shapedirs", "posedirs", "J_regressor", "weights"}) {
    SCOPED_TRACE(key);
    SyntheticModel m = MakeModel(24);
    std::vector<double>* values = std::string(key) == "v_template"    ? &m.v_template
                                  : std::string(key) == "shapedirs"   ? &m.shapedirs
                                  : std::string(key) == "posedirs"    ? &m.posedirs
                                  : std::string(key) == "J_regressor" ? &m.j_regressor
                                                                      : &m.weights;
    (*values)[5] =
        std::string(key) == "weights" ? std::numeric_limits<double>::infinity() : std::nan("");
    ExpectLoadError(Write(std::string("nan_") + key + ".npz", ModelMembers(m)),
                    std::string("key '") + key + "': value 5 is not finite");
  }
}

TEST_F(SmplNpzTest, RejectsObjectDtypeForARequiredKey) {
  Members members = ModelMembers(MakeModel(24));
  Member(members, "J_regressor") =
      NpyRaw("|O", {}, "\x80\x02csci\x00.");  // a pickled sparse matrix
  ExpectLoadError(Write("object.npz", members), "key 'J_regressor': dtype '|O': object array");
}

TEST_F(SmplNpzTest, RejectsWrongParentsAndJointCounts) {
  SyntheticModel m = MakeModel(24);
  m.parents[4] = 2;  // left_knee under right_hip
  ExpectLoadError(Write("parents.npz", ModelMembers(m)),
                  "parent of joint 4 (left_knee) is 2, expected 1");
  SyntheticModel h = MakeModel(52, 60, 16);
  h.parents[26] = 20;  // left_middle2 attached to the wrist
  ExpectLoadError(Write("parents_h.npz", ModelMembers(h)), "parent of joint 26 is 20, expected 25");
  SyntheticModel out_of_range = MakeModel(24);
  out_of_range.parents[7] = 99;
  ExpectLoadError(Write("parents_range.npz", ModelMembers(out_of_range)),
                  "parent of joint 7 is 99");
  const SyntheticModel mano_like = MakeModel(16);
  ExpectLoadError(Write("mano.npz", ModelMembers(mano_like)), "16 joints");
}

TEST_F(SmplNpzTest, RejectsBadFacesAndWeights) {
  SyntheticModel faces = MakeModel(24);
  faces.faces[7] = 30;  // == V
  ExpectLoadError(Write("faces.npz", ModelMembers(faces)), "key 'f': vertex index");
  SyntheticModel sum = MakeModel(24);
  sum.weights[3 * 24 + 1] += 0.125;
  ExpectLoadError(Write("sum.npz", ModelMembers(sum)), "weights of vertex 3 sum to 1.125");
  SyntheticModel negative = MakeModel(24);
  negative.weights[2 * 24 + 0] = -0.5;
  negative.weights[2 * 24 + 1] += 0.5;
  ExpectLoadError(Write("negative.npz", ModelMembers(negative)), "vertex 2 has weight -0.5");
}

}  // namespace
}  // namespace bodyfit
