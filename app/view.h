// SPDX-License-Identifier: MIT
// `bodyfit view OUT_DIR`: one self-contained HTML page of a folder that `bodyfit fit` wrote (the
// page itself: io/viewer_page.h). Functions here so that tests/app can call them.
#pragma once

#include <string>
#include <vector>

#include "bodyfit/io/viewer_page.h"

namespace bodyfit {

struct ViewOptions {
  std::string fit_dir;     // the folder `bodyfit fit --out` wrote
  std::string page_path;   // the page to write; empty: <fit_dir>/view.html
  std::string images_dir;  // where the photos are (DIR/<file name of the fit's image.path>);
                           // empty: each fit's image.path as written (relative to the current folder)
  std::string model_path;  // the body model for fits without a .glb; empty: each fit's model.file
  bool quiet = false;      // print nothing on success
};

// The photos of the folder, one per image stem, from its parameter files <stem>_<person>.json
// (schema bodyfit-fit; other JSON files are skipped): the people in the order of their index, each
// with its <stem>_<person>.glb, or where there is none a .glb posed from the file's parameters
// with the fit's model; the photo from the fit's image.path (none for a fit without a photo). The
// stems are sorted. Throws Error naming the file for a missing folder, a folder without fits, a
// parameter file that is not valid JSON or lacks a field, a corrupt .glb, a photo that is
// missing, unreadable or of another size than the fit's.
std::vector<ViewerPhoto> CollectViewerPhotos(const ViewOptions& o);

// Writes the page (atomically: a failure leaves no file) and returns the exit code. Throws Error
// as CollectViewerPhotos, and where the build had no three.js (ViewerScripts::missing).
int RunView(const ViewOptions& o);

}  // namespace bodyfit
