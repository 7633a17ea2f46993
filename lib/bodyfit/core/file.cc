// SPDX-License-Identifier: MIT
#include "bodyfit/core/file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "bodyfit/core/error.h"

namespace bodyfit {
namespace {

// Per-process counter for temporary and staging names (threads never share one).
std::atomic<uint64_t> g_name_counter{0};

std::string UniqueSuffix() { return std::to_string(::getpid()) + "." + std::to_string(g_name_counter++); }

// Writes all of `data` to `fd`, retrying short writes and EINTR.
bool WriteAll(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

std::string ReadFileToString(const std::string& path, uint64_t max_bytes) {
  struct stat st {};
  BODYFIT_CHECK(::stat(path.c_str(), &st) == 0) << path << ": cannot open (" << std::strerror(errno) << ")";
  BODYFIT_CHECK(S_ISREG(st.st_mode)) << path << ": not a regular file";
  BODYFIT_CHECK(max_bytes == 0 || static_cast<uint64_t>(st.st_size) <= max_bytes)
      << path << ": " << st.st_size << " bytes, larger than the limit of " << max_bytes << " bytes";
  std::ifstream in(path, std::ios::binary);
  BODYFIT_CHECK(in.good()) << path << ": cannot open for reading";
  std::ostringstream buffer;
  buffer << in.rdbuf();
  BODYFIT_CHECK(!in.bad()) << path << ": read error";
  return buffer.str();
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = path + ".tmp." + UniqueSuffix();
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  BODYFIT_CHECK(fd >= 0) << path << ": cannot write (" << std::strerror(errno) << ")";
  const bool written = WriteAll(fd, contents.data(), contents.size());
  const bool synced = written && ::fsync(fd) == 0;
  const bool closed = ::close(fd) == 0;
  if (!written || !synced || !closed) {
    ::unlink(tmp.c_str());
    BODYFIT_CHECK(false) << path << ": write failed (disk full?)";
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    BODYFIT_CHECK(false) << path << ": cannot rename temporary file (" << std::strerror(err) << ")";
  }
}

bool FileExists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

OutputSet::~OutputSet() {
  for (const Entry& e : entries_) ::unlink(e.staged.c_str());
}

std::string OutputSet::Stage(const std::string& final_path) {
  const size_t slash = final_path.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : final_path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? final_path : final_path.substr(slash + 1);
  // The final name stays the suffix, so writers that pick the format by extension still work.
  entries_.push_back({dir + ".part." + UniqueSuffix() + "." + name, final_path});
  return entries_.back().staged;
}

void OutputSet::Commit() {
  for (size_t i = 0; i < entries_.size(); ++i) {
    if (std::rename(entries_[i].staged.c_str(), entries_[i].final_path.c_str()) == 0) continue;
    const int err = errno;
    const std::string failed = entries_[i].final_path;
    for (size_t k = 0; k < i; ++k) ::unlink(entries_[k].final_path.c_str());
    entries_.erase(entries_.begin(), entries_.begin() + i);  // the destructor removes the rest
    BODYFIT_CHECK(false) << failed << ": cannot rename into place (" << std::strerror(err) << ")";
  }
  entries_.clear();
}

std::string OutputSet::WithFinalPaths(std::string message) const {
  for (const Entry& e : entries_)
    for (size_t at = message.find(e.staged); at != std::string::npos; at = message.find(e.staged, at))
      message.replace(at, e.staged.size(), e.final_path);
  return message;
}

std::vector<std::string> OutputSet::FinalPaths() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_) out.push_back(e.final_path);
  return out;
}

}  // namespace bodyfit
