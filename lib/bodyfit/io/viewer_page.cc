// SPDX-License-Identifier: MIT
// The HTML of `bodyfit view`: a fixed skeleton, the bundled scripts, the page's data as JSON.
#include "bodyfit/io/viewer_page.h"

#include <cmath>
#include <string>

#include "bodyfit/core/error.h"

// Exported by Debian's libtinygltf (the shared library that holds tinygltf's implementation), but
// declared in tiny_gltf.h only inside its TINYGLTF_IMPLEMENTATION part, which is compiled into
// that library and not here (io/gltf_writer.cc): the same declaration as there.
namespace tinygltf {
std::string base64_encode(unsigned char const* bytes_to_encode, unsigned int in_len);
}  // namespace tinygltf

namespace bodyfit {
namespace internal {
// io/viewer/viewer.js and viewer.css, compiled in by the generated viewer_scripts.cc.
const char* ViewerPageScript();
const char* ViewerPageStyle();
}  // namespace internal

namespace {

// The notice that three.js's licence (Expat, as /usr/share/doc/libjs-three/copyright states it)
// asks every copy to carry: the page holds one.
constexpr const char* kThreeJsNotice =
    "Copyright (c) 2010-2017 three.js authors\n"
    "Permission is hereby granted, free of charge, to any person obtaining a copy of this software and\n"
    "associated documentation files (the \"Software\"), to deal in the Software without restriction,\n"
    "including without limitation the rights to use, copy, modify, merge, publish, distribute,\n"
    "sublicense, and/or sell copies of the Software, and to permit persons to whom the Software is\n"
    "furnished to do so, subject to the following conditions:\n"
    "The above copyright notice and this permission notice shall be included in all copies or\n"
    "substantial portions of the Software.\n"
    "THE SOFTWARE IS PROVIDED \"AS IS\", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR IMPLIED, INCLUDING BUT\n"
    "NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY, FITNESS FOR A PARTICULAR PURPOSE AND\n"
    "NONINFRINGEMENT. IN NO EVENT SHALL THE AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM, DAMAGES\n"
    "OR OTHER LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR OTHERWISE, ARISING FROM, OUT OF OR IN\n"
    "CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE SOFTWARE.\n";

// Text that goes inside <script>...</script> must not close the element early: a JSON document
// can hold "</script>" in a string (a file name), and '<' only occurs inside strings, where the
// escape \u003c means the same character.
std::string JsonForScriptElement(const nlohmann::json& j) {
  const std::string text = j.dump();
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

nlohmann::json PhotoJson(const ViewerPhoto& photo) {
  const PinholeCamera& c = photo.camera;
  BODYFIT_CHECK(!photo.people.empty()) << photo.name << ": no people to show";
  BODYFIT_CHECK(c.width > 0 && c.height > 0 && c.fx > 0 && c.fy > 0 && std::isfinite(c.cx) && std::isfinite(c.cy))
      << photo.name << ": the camera has no image size or focal length";
  nlohmann::json people = nlohmann::json::array();
  for (const ViewerPerson& person : photo.people) {
    nlohmann::json fields = nlohmann::json::array();
    for (const auto& [name, value] : person.fields) fields.push_back({name, value});
    people.push_back({{"label", person.label}, {"glb", Base64(person.glb)}, {"fields", fields}});
  }
  return {{"name", photo.name},
          {"image", photo.image.empty() ? "" : "data:" + photo.image_mime + ";base64," + Base64(photo.image)},
          {"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"depth", photo.depth_m},
          {"people", people}};
}

}  // namespace

std::string Base64(const std::string& bytes) {
  BODYFIT_CHECK(bytes.size() < (1ull << 31)) << "base64: " << bytes.size() << " bytes is over 2 GiB";
  return tinygltf::base64_encode(reinterpret_cast<const unsigned char*>(bytes.data()),
                                 static_cast<unsigned int>(bytes.size()));
}

std::string ViewerPageHtml(const std::vector<ViewerPhoto>& photos, const ViewerScripts& scripts,
                           const std::string& title) {
  BODYFIT_CHECK(scripts.missing.empty()) << scripts.missing;
  BODYFIT_CHECK(!photos.empty()) << "no photos to show";
  nlohmann::json data = {{"photos", nlohmann::json::array()}};
  for (const ViewerPhoto& photo : photos) data["photos"].push_back(PhotoJson(photo));
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + EscapeHtml(title) +
          "</title>\n<style>\n";
  html += internal::ViewerPageStyle();
  html +=
      "</style>\n</head>\n<body class=\"interactive\">\n"
      "<div id=\"panel\"><h1>" + EscapeHtml(title) + "</h1>\n"
      "<select id=\"photo-select\" style=\"display: none\"></select>\n"
      "<button id=\"photo-view\">Photo view</button>\n"
      "<label>Meshes over the photo <input id=\"opacity\" type=\"range\" min=\"0\" max=\"1\" step=\"0.05\" "
      "value=\"0.8\"></label>\n"
      "<p class=\"hint\">Drag to orbit, wheel to zoom, right-drag to pan. The photo shows in the photo view.</p>\n"
      "<div id=\"message\"></div>\n<div id=\"people\"></div></div>\n"
      "<div id=\"area\"><div id=\"stage\"><img id=\"photo\" alt=\"\"></div></div>\n"
      "<!-- three.js r111 with its GLTFLoader and OrbitControls, from Debian's libjs-three.\n";
  html += kThreeJsNotice;
  html += "-->\n<script>\n";
  html += scripts.three;
  html += "\n</script>\n<script>\n";
  html += scripts.gltf_loader;
  html += "\n</script>\n<script>\n";
  html += scripts.orbit_controls;
  html += "\n</script>\n<script type=\"application/json\" id=\"bodyfit-data\">";
  html += JsonForScriptElement(data);
  html += "</script>\n<script>\n";
  html += internal::ViewerPageScript();
  html += "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace bodyfit
