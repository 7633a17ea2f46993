// SPDX-License-Identifier: MIT
// The self-contained HTML page of `bodyfit view`: photos with their fitted people's .glb drawn
// through each photo's camera (three.js), orbit controls and a list of the people. Everything is
// inline (the scripts, the photo and the meshes as base64), so the page needs no network and no
// other file. The page's own script and style are io/viewer/viewer.{js,css}; three.js r111 and its
// GLTFLoader and OrbitControls come from Debian's libjs-three, found when the build is configured
// (BODYFIT_THREEJS_DIR) and compiled into the library (BundledViewerScripts).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "bodyfit/geometry/camera.h"

namespace bodyfit {

struct ViewerPerson {
  std::string label;  // e.g. "person 0"
  std::string glb;    // the person's .glb, bytes (glTF frame: x_gl = diag(1, -1, -1) x_cam)
  // What the list shows under the label, in this order: (name, number or string), e.g.
  // ("2D error (px)", 3.0), ("prior", "gmm").
  std::vector<std::pair<std::string, nlohmann::json>> fields;
};

struct ViewerPhoto {
  std::string name;        // shown in the photo selector, e.g. the image's stem
  std::string image;       // the photo's file bytes (JPEG, PNG, WebP, BMP); empty: none
  std::string image_mime;  // e.g. "image/jpeg"
  PinholeCamera camera;    // the fit's intrinsics and image size (width, height > 0)
  double depth_m = 3.0;    // how far in front of the camera the page's orbit centre lies
  std::vector<ViewerPerson> people;
};

// three.js and the two example scripts the page uses (non-module builds that extend the global
// THREE), as JavaScript source.
struct ViewerScripts {
  std::string three;           // three.min.js
  std::string gltf_loader;     // examples/js/loaders/GLTFLoader.js
  std::string orbit_controls;  // examples/js/controls/OrbitControls.js
  // Empty when the three files were found; else why not (e.g. which package is missing).
  std::string missing;
};

// The scripts found when the build was configured (from BODYFIT_THREEJS_DIR, Debian's
// libjs-three by default), or ViewerScripts::missing saying what to install.
const ViewerScripts& BundledViewerScripts();

// The page. Throws Error for no photos, a photo without people or without a size, or scripts
// with `missing` set.
std::string ViewerPageHtml(const std::vector<ViewerPhoto>& photos, const ViewerScripts& scripts,
                           const std::string& title);

// Standard base64 (RFC 4648, with padding) of `bytes`.
std::string Base64(const std::string& bytes);

}  // namespace bodyfit
