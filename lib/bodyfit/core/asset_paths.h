// SPDX-License-Identifier: MIT
// Where the shipped data files are (the default body model, the pose priors): found once at
// start-up by the program (ResolveAssetPaths) and passed down. The library itself reads no
// environment variable and holds no built-in path; its loaders take explicit paths.
#pragma once

#include <string>

namespace bodyfit {

// An assets folder (laid out like assets/ in the source tree: body_model/, prior/) and the files
// in it that the library loads by default.
struct AssetPaths {
  std::string dir;     // the assets folder
  std::string source;  // how `dir` was chosen: "--assets", "BODYFIT_ASSETS", "install prefix",
                       // "source tree" or "none found"
  std::string body_model;    // <dir>/body_model/bodyfit_neutral.bfm, or $BODYFIT_MODEL
  std::string posendf;       // <dir>/prior/posendf_default.bpn, or $BODYFIT_POSENDF
  std::string posendf_open;  // <dir>/prior/posendf_open.bpn, or $BODYFIT_POSENDF_OPEN
  std::string gmm;           // <dir>/prior/gmm8.json, or $BODYFIT_GMM
  std::string gmm_open;      // <dir>/prior/gmm8_open.json, or $BODYFIT_GMM_OPEN
  std::string lifter;        // <dir>/lifter/lifter_default.blf, or $BODYFIT_LIFTER
};

// The files of the assets folder `dir`, without looking at the environment (`source` is left
// empty). For tools and tests that know their folder.
AssetPaths AssetPathsIn(const std::string& dir);

// The candidates of ResolveAssetPaths, in their order.
struct AssetSearch {
  std::string flag_dir;     // --assets DIR; empty: not given
  std::string executable;   // the running program's path; empty: no install-prefix candidate
  std::string install_rel;  // the assets folder relative to the executable's folder
                            // (e.g. "../share/bodyfit", from the install layout)
  std::string source_tree;  // the build's own assets/ (BODYFIT_ASSETS_DIR); empty: none
};

// Chooses the assets folder, the first of:
//   1. search.flag_dir (--assets DIR);
//   2. $BODYFIT_ASSETS;
//   3. <folder of search.executable>/<search.install_rel> if that folder exists (an installed
//      binary: <prefix>/bin/bodyfit finds <prefix>/share/bodyfit);
//   4. search.source_tree if that folder exists, unless $BODYFIT_NO_SOURCE_ASSETS is set and not
//      empty (for tests of an installed binary, which must not fall back to the source tree).
// A folder given by 1 or 2 must exist (else Error naming it). With none found, `dir` is the
// install-prefix folder (or else the source tree), so that a missing file is reported where an
// installed binary looks for it, and `source` is "none found". Then each file's own variable
// ($BODYFIT_MODEL, $BODYFIT_POSENDF, $BODYFIT_POSENDF_OPEN, $BODYFIT_GMM, $BODYFIT_GMM_OPEN,
// $BODYFIT_LIFTER),
// where set and not empty, replaces that one file. Empty variables count as unset.
AssetPaths ResolveAssetPaths(const AssetSearch& search);

// The path of the running program (/proc/self/exe), or `fallback` (argv[0]) where that cannot be
// read.
std::string ExecutablePath(const std::string& fallback);

}  // namespace bodyfit
