// SPDX-License-Identifier: MIT
// The whole `bodyfit fit` item path (app/fit_item.h): command checks, camera checks, keypoint
// reading, fitting, rendering the overlay, side view and debug drawing, and writing the item's
// files. The input is a JSON object of options, a line "===", and the keypoint file:
//   {"width": W, "height": H, "fx": F, "fy": F, "cx": X, "cy": Y, "focal": F, "fov": DEG,
//    "principal_point": [X, Y], "person": N, "max_people": N, "min_confidence": C, "format": "auto"}
// Every member is optional; a non-object or malformed first part means no options. The image size
// is capped at 640 x 640 and the intrinsics go through --intrinsics (a file), the rest through
// the command options, so a fuzzed camera reaches the checks exactly as a user's would. The
// time per input is small: one person, no extra starts, no prior, --item-timeout 2 s, no .glb.
// Expected failures: bodyfit::Error (UsageError is one); anything else is a crash.
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "bodyfit/core/file.h"
#include "commands.h"
#include "fit_item.h"
#include "fuzz_util.h"

namespace {

struct Setup {
  std::string dir;
  bodyfit::FitCommandOptions base;
};

Setup& GetSetup() {
  static Setup s = [] {
    Setup setup;
    setup.dir = "/tmp/bodyfit_fuzz_fit_item_" + std::to_string(::getpid());
    std::filesystem::create_directories(setup.dir + "/out");
    bodyfit::FitCommandOptions& o = setup.base;
    o.model_path = BODYFIT_FUZZ_MODEL;
    o.out_dir = setup.dir + "/out";
    o.prior = "none";
    o.starts = 0;
    o.flip = "never";
    o.max_people = 1;
    o.item_timeout_s = 2.0;
    o.no_gltf = true;
    o.quiet = true;
    return setup;
  }();
  return s;
}

template <typename T>
void Take(const nlohmann::json& j, const char* key, T* out) {
  if (j.contains(key) && j[key].is_number()) *out = j[key].get<T>();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bodyfit;
  Setup& setup = GetSetup();
  const fuzz::TwoFiles parts = fuzz::SplitTwoFiles(data, size);
  nlohmann::json options = nlohmann::json::parse(parts.first, nullptr, /*allow_exceptions=*/false);
  if (!options.is_object()) options = nlohmann::json::object();
  FitCommandOptions o = setup.base;
  int width = 640, height = 480;
  Take(options, "width", &width);
  Take(options, "height", &height);
  o.image_size = std::to_string(std::clamp(width, -1, 640)) + "x" + std::to_string(std::clamp(height, -1, 640));
  if (options.contains("focal")) o.focal_given = true, Take(options, "focal", &o.focal);
  if (options.contains("fov")) o.fov_given = true, Take(options, "fov", &o.fov_deg);
  if (options.contains("principal_point") && options["principal_point"].is_array())
    for (const auto& v : options["principal_point"])
      if (v.is_number()) o.principal_point.push_back(v.get<double>());
  Take(options, "person", &o.person);
  Take(options, "max_people", &o.max_people);
  o.max_people = std::clamp(o.max_people, 0, 2);
  Take(options, "min_confidence", &o.min_confidence);
  if (options.contains("format") && options["format"].is_string()) o.keypoint_format = options["format"].get<std::string>();
  nlohmann::json intrinsics = nlohmann::json::object();
  for (const char* key : {"fx", "fy", "cx", "cy", "K"})
    if (options.contains(key)) intrinsics[key] = options[key];
  const std::string keypoints = setup.dir + "/item_keypoints.json";
  WriteFileAtomically(keypoints, parts.second);
  if (!intrinsics.empty()) {
    o.intrinsics_path = setup.dir + "/intrinsics.json";
    WriteFileAtomically(o.intrinsics_path, intrinsics.dump());
  }
  fuzz::Expect([&] {
    ValidateFitCommand(&o);
    const FitContext ctx = MakeFitContext(o);
    FitItem(ctx, "", keypoints);
  });
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(o.out_dir, ec)) std::filesystem::remove(e.path(), ec);
  return 0;
}
