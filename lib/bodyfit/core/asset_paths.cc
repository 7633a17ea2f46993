// SPDX-License-Identifier: MIT
#include "bodyfit/core/asset_paths.h"

#include <cstdlib>
#include <filesystem>

#include "bodyfit/core/error.h"

namespace bodyfit {
namespace {

namespace fs = std::filesystem;

// The value of an environment variable; empty when unset.
std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value == nullptr ? std::string() : std::string(value);
}

bool IsDirectory(const std::string& path) {
  std::error_code ec;
  return !path.empty() && fs::is_directory(path, ec);
}

void OverrideFromEnv(const char* name, std::string* path) {
  const std::string value = Env(name);
  if (!value.empty()) *path = value;
}

}  // namespace

AssetPaths AssetPathsIn(const std::string& dir) {
  AssetPaths a;
  a.dir = dir;
  a.body_model = dir + "/body_model/bodyfit_neutral.bfm";
  a.posendf = dir + "/prior/posendf_default.bpn";
  a.posendf_open = dir + "/prior/posendf_open.bpn";
  a.gmm = dir + "/prior/gmm8.json";
  a.gmm_open = dir + "/prior/gmm8_open.json";
  a.lifter = dir + "/lifter/lifter_default.blf";
  return a;
}

AssetPaths ResolveAssetPaths(const AssetSearch& search) {
  std::string install_dir;
  if (!search.executable.empty() && !search.install_rel.empty())
    install_dir = (fs::path(search.executable).parent_path() / search.install_rel).lexically_normal().string();
  const bool source_allowed = Env("BODYFIT_NO_SOURCE_ASSETS").empty();
  const std::string env_dir = Env("BODYFIT_ASSETS");
  std::string dir, source;
  if (!search.flag_dir.empty()) {
    BODYFIT_CHECK(IsDirectory(search.flag_dir)) << "--assets " << search.flag_dir << ": not a folder";
    dir = search.flag_dir, source = "--assets";
  } else if (!env_dir.empty()) {
    BODYFIT_CHECK(IsDirectory(env_dir)) << "BODYFIT_ASSETS=" << env_dir << ": not a folder";
    dir = env_dir, source = "BODYFIT_ASSETS";
  } else if (IsDirectory(install_dir)) {
    dir = install_dir, source = "install prefix";
  } else if (source_allowed && IsDirectory(search.source_tree)) {
    dir = search.source_tree, source = "source tree";
  } else {
    dir = !install_dir.empty() || !source_allowed ? install_dir : search.source_tree;
    source = "none found";
  }
  AssetPaths a = AssetPathsIn(dir);
  a.source = source;
  OverrideFromEnv("BODYFIT_MODEL", &a.body_model);
  OverrideFromEnv("BODYFIT_POSENDF", &a.posendf);
  OverrideFromEnv("BODYFIT_POSENDF_OPEN", &a.posendf_open);
  OverrideFromEnv("BODYFIT_GMM", &a.gmm);
  OverrideFromEnv("BODYFIT_GMM_OPEN", &a.gmm_open);
  OverrideFromEnv("BODYFIT_LIFTER", &a.lifter);
  return a;
}

std::string ExecutablePath(const std::string& fallback) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fallback : exe.string();
}

}  // namespace bodyfit
