// SPDX-License-Identifier: MIT
// `bodyfit view OUT_DIR [--out FILE]`: the folder's fits as one HTML page (app/view.h).
#include "view.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <regex>

#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/io/gltf_writer.h"
#include "bodyfit/io/params_json.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/render/image_io.h"
#include "commands.h"

namespace bodyfit {
namespace {

namespace fs = std::filesystem;

// A bodyfit parameter file is about 30 KB; anything far larger is not one.
constexpr uint64_t kMaxFitFileBytes = 64ull << 20;
// A person's .glb is about 1 MB (the default model); tinygltf takes sizes below 4 GiB.
constexpr uint64_t kMaxGlbBytes = 1ull << 30;

// A parameter file of the folder: <stem>_<person>.json with schema bodyfit-fit.
struct FitFile {
  std::string path;
  int person = 0;
  nlohmann::json json;
};

// The JSON of `path`, or null when it is valid JSON of another kind (not a bodyfit fit).
nlohmann::json ReadFitJson(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFileToString(path, kMaxFitFileBytes));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || j.value("schema", nlohmann::json()) != "bodyfit-fit") return nullptr;
  return j;
}

// j[key] as a number; Error naming the file where it is missing or not a number.
double Number(const nlohmann::json& j, const char* key, const std::string& path, const char* where) {
  const auto it = j.find(key);
  BODYFIT_CHECK(it != j.end() && it->is_number() && std::isfinite(it->get<double>()))
      << path << ": " << where << key << " is missing or not a finite number";
  return it->get<double>();
}

PinholeCamera FitCamera(const nlohmann::json& j, const std::string& path) {
  const auto it = j.find("camera");
  BODYFIT_CHECK(it != j.end() && it->is_object()) << path << ": no camera";
  PinholeCamera c;
  c.fx = Number(*it, "fx", path, "camera.");
  c.fy = Number(*it, "fy", path, "camera.");
  c.cx = Number(*it, "cx", path, "camera.");
  c.cy = Number(*it, "cy", path, "camera.");
  const double w = Number(*it, "width", path, "camera."), h = Number(*it, "height", path, "camera.");
  BODYFIT_CHECK(c.fx > 0 && c.fy > 0 && w >= 1 && h >= 1 && w <= 1e6 && h <= 1e6)
      << path << ": the camera has no valid focal length or image size";
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  return c;
}

// The bytes of a .glb, checked by parsing it (tinygltf): a corrupt file is an error naming it.
std::string ReadGlb(const std::string& path) {
  std::string bytes = ReadFileToString(path, kMaxGlbBytes);
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<unsigned int>(bytes.size()));
  while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
  for (char& c : err) c = c == '\n' ? ' ' : c;
  BODYFIT_CHECK(ok && !model.meshes.empty()) << path << ": not a valid glTF binary with a mesh"
                                             << (err.empty() ? "" : " (" + err + ")");
  return bytes;
}

// The person's mesh: its .glb, or one posed from the file's parameters with the fit's model.
std::string PersonGlb(const ViewOptions& o, const FitFile& fit, const PinholeCamera& camera,
                      std::map<std::string, std::unique_ptr<BodyModel>>* models) {
  const std::string glb_path = fit.path.substr(0, fit.path.size() - 5) + ".glb";
  if (fs::exists(glb_path)) return ReadGlb(glb_path);
  std::string model_path = o.model_path;
  if (model_path.empty()) {
    const nlohmann::json model = fit.json.value("model", nlohmann::json::object());
    BODYFIT_CHECK(model.is_object() && model.value("file", nlohmann::json()).is_string())
        << fit.path << ": no " << glb_path << " and no model.file to pose the body with (--model FILE)";
    model_path = model["file"].get<std::string>();
  }
  std::unique_ptr<BodyModel>& model = (*models)[model_path];
  if (!model) model = std::make_unique<BodyModel>(LoadBodyModel(model_path));
  GltfExportOptions options;
  options.include_camera = false;
  try {
    return BodyToGlb(*model, BodyParamsFromJson(fit.json, fit.path), camera, options);
  } catch (const Error& e) {
    throw Error(fit.path + ": " + e.what());
  }
}

// The photo's bytes for an <img>: the file itself for formats a browser shows, else PNG. Checks
// that the (upright) photo has the fit's size.
void ReadPhoto(const std::string& path, const PinholeCamera& camera, const std::string& fit_path, ViewerPhoto* photo) {
  const std::optional<ImageHeader> header = ReadImageHeader(path);
  BODYFIT_CHECK(header) << path << ": not a photo of a format bodyfit reads (JPEG, PNG, BMP, TIFF, WebP, PNM)";
  const cv::Mat image = ReadImageWithinBudget(path, kDefaultMaxImagePixels);
  BODYFIT_CHECK(image.cols == camera.width && image.rows == camera.height)
      << path << ": the photo is " << image.cols << " x " << image.rows << ", the fit " << fit_path << " was of "
      << camera.width << " x " << camera.height << " (another photo?)";
  static const std::map<std::string, std::string> kShown = {
      {"jpeg", "image/jpeg"}, {"png", "image/png"}, {"webp", "image/webp"}, {"bmp", "image/bmp"}};
  const auto shown = kShown.find(header->format);
  if (shown != kShown.end()) {
    photo->image = ReadFileToString(path);
    photo->image_mime = shown->second;
  } else {
    photo->image = EncodePng(image, 6);
    photo->image_mime = "image/png";
  }
}

std::string PhotoPath(const ViewOptions& o, const nlohmann::json& fit, const std::string& fit_path) {
  const nlohmann::json image = fit.value("image", nlohmann::json::object());
  const nlohmann::json path = image.is_object() ? image.value("path", nlohmann::json("")) : nlohmann::json("");
  BODYFIT_CHECK(path.is_string()) << fit_path << ": image.path is not a string";
  const std::string written = path.get<std::string>();
  if (written.empty()) return "";  // fitted without a photo (--image-size)
  const std::string found = o.images_dir.empty() ? written : (fs::path(o.images_dir) / fs::path(written).filename()).string();
  BODYFIT_CHECK(fs::exists(found)) << found << ": the photo of " << fit_path << " is not there"
                                   << (o.images_dir.empty() ? " (--images DIR says where the photos are)" : "");
  return found;
}

std::vector<std::pair<std::string, nlohmann::json>> PersonFields(const nlohmann::json& j) {
  std::vector<std::pair<std::string, nlohmann::json>> fields;
  const auto add = [&](const std::string& name, const char* key) {
    const auto it = j.find(key);
    if (it != j.end() && (it->is_number() || it->is_string())) fields.emplace_back(name, *it);
  };
  add("2D error (px)", "mean_error_px");
  add("prior", "prior");
  add("final energy", "final_energy");
  const auto energies = j.find("energies");
  if (energies != j.end() && energies->is_object())
    for (const auto& [name, value] : energies->items())
      if (value.is_number()) fields.emplace_back("energy: " + name, value);
  const auto time = j.find("time_s");
  if (time != j.end() && time->is_number()) fields.emplace_back("time (ms)", 1e3 * time->get<double>());
  return fields;
}

}  // namespace

std::vector<ViewerPhoto> CollectViewerPhotos(const ViewOptions& o) {
  BODYFIT_CHECK(fs::is_directory(o.fit_dir)) << o.fit_dir << ": no such folder";
  static const std::regex kParams(R"((.+)_([0-9]+)\.json)");
  std::map<std::string, std::vector<FitFile>> by_stem;
  std::error_code ec;
  for (fs::directory_iterator it(o.fit_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::smatch m;
    if (name[0] == '.' || !std::regex_match(name, m, kParams) || !it->is_regular_file()) continue;
    FitFile fit;
    fit.path = it->path().string();
    fit.json = ReadFitJson(fit.path);
    if (fit.json.is_null()) continue;
    fit.person = static_cast<int>(std::min(std::stol(m[2].str().substr(0, 9)), 999999999L));
    by_stem[m[1].str()].push_back(std::move(fit));
  }
  BODYFIT_CHECK(!ec) << o.fit_dir << ": cannot list the folder (" << ec.message() << ")";
  BODYFIT_CHECK(!by_stem.empty()) << o.fit_dir
                                  << ": no fits in this folder (no <stem>_<person>.json written by bodyfit fit)";
  std::map<std::string, std::unique_ptr<BodyModel>> models;  // by path, loaded once
  std::vector<ViewerPhoto> photos;
  for (auto& [stem, fits] : by_stem) {
    std::sort(fits.begin(), fits.end(), [](const FitFile& a, const FitFile& b) { return a.person < b.person; });
    ViewerPhoto photo;
    photo.name = stem;
    photo.camera = FitCamera(fits.front().json, fits.front().path);
    double depth_sum = 0.0;
    for (const FitFile& fit : fits) {
      const PinholeCamera camera = FitCamera(fit.json, fit.path);
      BODYFIT_CHECK(camera.width == photo.camera.width && camera.height == photo.camera.height)
          << fit.path << ": another image size than " << fits.front().path;
      const nlohmann::json transl = fit.json.value("transl", nlohmann::json());
      BODYFIT_CHECK(transl.is_array() && transl.size() == 3 && transl[2].is_number())
          << fit.path << ": transl is missing or not 3 numbers";
      depth_sum += transl[2].get<double>();
      ViewerPerson person;
      person.label = "person " + std::to_string(fit.person);
      person.glb = PersonGlb(o, fit, camera, &models);
      person.fields = PersonFields(fit.json);
      photo.people.push_back(std::move(person));
    }
    photo.depth_m = std::max(0.5, depth_sum / fits.size());
    const std::string photo_path = PhotoPath(o, fits.front().json, fits.front().path);
    if (!photo_path.empty()) ReadPhoto(photo_path, photo.camera, fits.front().path, &photo);
    photos.push_back(std::move(photo));
  }
  return photos;
}

int RunView(const ViewOptions& o) {
  const ViewerScripts& scripts = BundledViewerScripts();
  BODYFIT_CHECK(scripts.missing.empty()) << "view: " << scripts.missing;
  const std::vector<ViewerPhoto> photos = CollectViewerPhotos(o);
  const std::string page_path = o.page_path.empty() ? (fs::path(o.fit_dir) / "view.html").string() : o.page_path;
  const std::string title = "bodyfit view: " + fs::path(o.fit_dir).lexically_normal().filename().string();
  WriteFileAtomically(page_path, ViewerPageHtml(photos, scripts, title));
  if (!o.quiet) {
    size_t people = 0;
    for (const ViewerPhoto& photo : photos) people += photo.people.size();
    std::printf("%zu photo(s), %zu people -> %s\n", photos.size(), people, page_path.c_str());
  }
  return kExitOk;
}

void RegisterViewCommand(CLI::App* app, CommandRunner* runner, const AssetPaths& assets) {
  auto o = std::make_shared<ViewOptions>();
  CLI::App* cmd = app->add_subcommand(
      "view", "Write one self-contained HTML page of a `bodyfit fit` folder: the photos with the fitted meshes "
              "through the photo's camera, orbit controls, the people's errors (three.js, no network needed)");
  cmd->add_option("dir", o->fit_dir, "The folder that bodyfit fit --out wrote")->required();
  cmd->add_option("--out", o->page_path, "The page to write (default: DIR/view.html)");
  cmd->add_option("--images", o->images_dir,
                  "Folder of the photos (default: each fit's image.path, relative to the current folder)");
  cmd->add_option("--model", o->model_path,
                  "Body model for fits without a .glb (default: the model file each fit names)");
  cmd->add_flag("--quiet", o->quiet, "Print nothing on success");
  cmd->callback([o, runner] { *runner = [o] { return RunView(*o); }; });
}

}  // namespace bodyfit
