// SPDX-License-Identifier: MIT
// File helpers: whole-file reads with clear errors, atomic writes (temp file + rename), so a
// failed or killed writer never leaves a partial output file, and OutputSet, which makes the
// files of one result appear together or not at all.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bodyfit {

// Reads a whole file as bytes. Throws Error("<path>: cannot open ...") when unreadable, and
// Error("<path>: ... larger than the limit") when it has more than `max_bytes` bytes (checked
// with stat before reading; 0: no limit).
std::string ReadFileToString(const std::string& path, uint64_t max_bytes = 0);

// Writes `contents` to `path` atomically: writes a temporary `<path>.tmp.<pid>.<n>` in the same
// directory (n counts up per process, so threads and processes never share a name), created with
// O_CREAT | O_EXCL | O_NOFOLLOW (a file or symlink planted at that name is never opened or
// followed; the next n is tried), flushes and fsyncs it, then renames it over `path`. Throws
// Error naming the path on failure and removes the temporary file.
void WriteFileAtomically(const std::string& path, const std::string& contents);

// True if a regular file exists at `path`.
bool FileExists(const std::string& path);

// The files of one result (e.g. one image's parameter files, meshes and pictures), made visible
// together: each file is first written (by any writer that takes a path, atomically) to the
// staging name that Stage() returns, a unique hidden name in the same directory that ends in
// the final name (so writers that choose the format by extension work); Commit() then
// renames them into place in the order they were staged (so stage the completeness marker last),
// and the destructor removes whatever was staged but not committed. A failure while writing
// (disk full, a bad value) therefore leaves none of the new files, and a killed process at most
// hidden `.part.<pid>.<n>.<name>` files. Not thread-safe; one OutputSet per thread.
class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();

  // Registers `final_path` and returns the path to write it to now.
  std::string Stage(const std::string& final_path);
  // Renames every staged file to its final path, in staging order. If a rename fails, the files
  // already renamed by this call are removed again, the rest discarded, and Error thrown.
  void Commit();
  // The final paths staged so far.
  std::vector<std::string> FinalPaths() const;
  // `message` with every staging path in it replaced by its final path (for errors of writers
  // that were given a staging path).
  std::string WithFinalPaths(std::string message) const;

 private:
  struct Entry {
    std::string staged, final_path;
  };
  std::vector<Entry> entries_;
};

}  // namespace bodyfit
