// SPDX-License-Identifier: MIT
#include "bodyfit/core/file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "bodyfit/core/error.h"

namespace bodyfit {
namespace {

std::string TempDir() {
  char tmpl[] = "/tmp/bodyfit_file_test_XXXXXX";
  return mkdtemp(tmpl);
}

TEST(FileTest, AtomicWriteReplacesAndLeavesNoTemporary) {
  const std::string dir = TempDir();
  const std::string path = dir + "/out.txt";
  WriteFileAtomically(path, "first");
  WriteFileAtomically(path, "second");
  EXPECT_EQ(ReadFileToString(path), "second");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  std::filesystem::remove_all(dir);
}

TEST(FileTest, WriteIntoMissingDirectoryNamesThePath) {
  try {
    WriteFileAtomically("/nonexistent_dir_bodyfit/out.txt", "x");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_bodyfit/out.txt"), std::string::npos);
  }
}

TEST(FileTest, ReadMissingFileNamesThePath) {
  EXPECT_FALSE(FileExists("/nonexistent_bodyfit_file"));
  try {
    ReadFileToString("/nonexistent_bodyfit_file");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_bodyfit_file: cannot open"), std::string::npos);
  }
}

TEST(FileTest, ReadingADirectoryIsAnError) { EXPECT_THROW(ReadFileToString("/tmp"), Error); }

int CountEntries(const std::string& dir) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.exists() || e.is_symlink();
  return n;
}

TEST(FileTest, ReadOverTheSizeLimitIsRefusedBeforeReading) {
  const std::string dir = TempDir();
  WriteFileAtomically(dir + "/big.txt", std::string(2000, 'x'));
  EXPECT_EQ(ReadFileToString(dir + "/big.txt", 2000).size(), 2000u);
  try {
    ReadFileToString(dir + "/big.txt", 1999);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("big.txt: 2000 bytes, larger than the limit of 1999 bytes"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

// Batch threads write files of one item each; two threads writing the same path at once must
// not share a temporary name (they did: "<path>.tmp.<pid>", and one rename failed).
TEST(FileTest, ConcurrentWritersOfOnePathNeverCollide) {
  const std::string dir = TempDir();
  const std::string path = dir + "/same.txt";
  std::vector<std::thread> threads;
  std::vector<int> failures(8, 0);
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        try {
          WriteFileAtomically(path, std::string(1000 + t, static_cast<char>('a' + t)));
        } catch (const Error&) {
          ++failures[t];
        }
      }
    });
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < 8; ++t) EXPECT_EQ(failures[t], 0) << "thread " << t;
  const std::string text = ReadFileToString(path);
  ASSERT_GE(text.size(), 1000u);
  EXPECT_EQ(text, std::string(text.size(), text[0]));  // one writer's whole content, not a mix
  EXPECT_EQ(CountEntries(dir), 1);                     // no temporary left behind
  std::filesystem::remove_all(dir);
}

// A symlink planted at the temporary name (e.g. in a shared --out) is neither followed nor
// overwritten: the victim keeps its content and the write still succeeds under another name.
TEST(FileTest, PlantedSymlinksAtTemporaryNamesAreNotFollowed) {
  const std::string dir = TempDir();
  const std::string victim = dir + "/victim.txt";
  std::ofstream(victim) << "precious";
  const std::string path = dir + "/out.txt";
  const std::string pid = std::to_string(::getpid());
  std::filesystem::create_symlink(victim, path + ".tmp." + pid);  // the old fixed name
  for (int n = 0; n < 60; ++n) std::filesystem::create_symlink(victim, path + ".tmp." + pid + "." + std::to_string(n));
  WriteFileAtomically(path, "new");
  EXPECT_EQ(ReadFileToString(victim), "precious");
  EXPECT_EQ(ReadFileToString(path), "new");
  EXPECT_FALSE(std::filesystem::is_symlink(path));
  std::filesystem::remove_all(dir);
}

TEST(FileTest, OutputSetAppearsTogetherOnCommit) {
  const std::string dir = TempDir();
  {
    OutputSet set;
    WriteFileAtomically(set.Stage(dir + "/a.png"), "A");
    WriteFileAtomically(set.Stage(dir + "/a_0.json"), "J");
    EXPECT_FALSE(FileExists(dir + "/a.png"));  // staged under a hidden name until Commit
    EXPECT_FALSE(FileExists(dir + "/a_0.json"));
    EXPECT_EQ(set.FinalPaths(), (std::vector<std::string>{dir + "/a.png", dir + "/a_0.json"}));
    const std::string staged = set.Stage(dir + "/a.glb");
    EXPECT_EQ(staged.substr(staged.size() - 6), ".a.glb");  // the extension survives for format-by-name writers
    EXPECT_EQ(set.WithFinalPaths(staged + ": write failed"), dir + "/a.glb: write failed");
    WriteFileAtomically(staged, "G");
    set.Commit();
  }
  EXPECT_EQ(ReadFileToString(dir + "/a.png"), "A");
  EXPECT_EQ(ReadFileToString(dir + "/a_0.json"), "J");
  EXPECT_EQ(ReadFileToString(dir + "/a.glb"), "G");
  EXPECT_EQ(CountEntries(dir), 3);
  std::filesystem::remove_all(dir);
}

TEST(FileTest, OutputSetLeavesNothingWhenAWriteFails) {
  const std::string dir = TempDir();
  try {
    OutputSet set;
    WriteFileAtomically(set.Stage(dir + "/b.glb"), "mesh");
    WriteFileAtomically(set.Stage(dir + "/missing_dir/b.png"), "picture");  // fails
    set.Commit();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing_dir"), std::string::npos) << e.what();
  }
  EXPECT_EQ(CountEntries(dir), 0);  // neither b.glb nor its staged copy
  std::filesystem::remove_all(dir);
}

TEST(FileTest, OutputSetRollsBackWhenARenameFails) {
  const std::string dir = TempDir();
  std::filesystem::create_directory(dir + "/c_0.json");  // a folder where the last file goes
  {
    OutputSet set;
    WriteFileAtomically(set.Stage(dir + "/c.png"), "A");
    WriteFileAtomically(set.Stage(dir + "/c_0.json"), "J");
    EXPECT_THROW(set.Commit(), Error);
  }
  EXPECT_FALSE(FileExists(dir + "/c.png"));  // renamed, then removed again
  EXPECT_EQ(CountEntries(dir), 1);            // only the folder
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bodyfit
