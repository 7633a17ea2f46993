// SPDX-License-Identifier: MIT
#include "fit_item.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>

#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/fit/fitter.h"
#include "bodyfit/fit/lifter.h"
#include "bodyfit/io/camera_io.h"
#include "bodyfit/io/fit_json.h"
#include "bodyfit/io/gltf_scene.h"
#include "bodyfit/io/gltf_writer.h"
#include "bodyfit/io/init_params.h"
#include "bodyfit/io/mesh_io.h"
#include "bodyfit/keypoints/keypoints_io.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/lbs.h"
#include "bodyfit/prior/named_prior.h"
#include "bodyfit/render/debug_drawing.h"
#include "bodyfit/render/image_io.h"
#include "bodyfit/render/overlay.h"
#include "commands.h"

namespace bodyfit {
namespace {

// The person's entry in <stem>_scene.glb: what its own .glb holds (name, extras) and the colour
// of the person in the overlay (PersonColour(n), BGR 0..255 sRGB, to linear RGB).
ScenePerson MakeScenePerson(const FitResult& r, const FitRecordInfo& info, int n) {
  ScenePerson person;
  person.params = r.params;
  person.name = "person_" + std::to_string(info.person_index);
  person.extras = {{"image", info.image_path},       {"keypoints", info.keypoints_path},
                   {"person_index", info.person_index}, {"person_id", info.person_id},
                   {"mean_error_px", r.mean_error_px}};
  const cv::Scalar bgr = PersonColour(n);
  for (int c = 0; c < 3; ++c) {
    const double srgb = bgr[2 - c] / 255.0;  // sRGB -> linear (IEC 61966-2-1)
    person.colour[c] = srgb <= 0.04045 ? srgb / 12.92 : std::pow((srgb + 0.055) / 1.055, 2.4);
  }
  return person;
}

// <base>.glb (unless --no-gltf) and <base>.<obj|ply> (with --mesh-format) for one fitted person.
// The plain meshes are in the camera frame (OpenCV, metres), like joints_3d in the JSON, or with
// --mesh-frame y-up in the .glb's frame (io/mesh_io.h MeshFrame); the .glb converts to glTF's
// +y-up, -z-forward frame (see io/gltf_writer.h).
void WritePersonMeshes(const FitCommandOptions& o, const BodyModel& model, const FitResult& r, const FitInput& input,
                       const ScenePerson& person, const std::string& base, OutputSet* outputs) {
  if (!o.no_gltf) {
    GltfExportOptions gltf;
    gltf.include_baked_mesh = o.gltf_baked_mesh;
    gltf.body_name = person.name;
    gltf.extras = person.extras;
    WriteBodyGlb(outputs->Stage(base + ".glb"), model, r.params, input.camera, gltf);
  }
  if (!o.mesh_format.empty()) {
    const MeshFrame frame = o.mesh_frame == "y-up" ? MeshFrame::kYUp : MeshFrame::kCamera;
    WriteMesh(outputs->Stage(base + "." + o.mesh_format),
              CameraVerticesInFrame(PoseBody(model, r.params, /*with_mesh=*/true).vertices, frame), model.faces);
  }
}

// Files of an earlier run of item `stem` in `dir` that this run did not write (not in `keep`):
// removed after a complete new set is in place, so a rerun on a file with fewer people leaves no
// stale <stem>_<N>.json. A person's files go only if <stem>_<N>.json is a bodyfit parameter file
// ("schema": "bodyfit-fit"), so an input that merely has such a name (another item's keypoints
// x_1.json beside x.json) is never touched; the pictures <stem>_{overlay,side,keypoints}.png and
// <stem>_scene.glb are bodyfit's names.
void RemoveStaleItemFiles(const std::string& dir, const std::string& stem, const std::vector<std::string>& keep) {
  namespace fs = std::filesystem;
  const auto kept = [&](const std::string& path) { return std::find(keep.begin(), keep.end(), path) != keep.end(); };
  std::error_code ec;
  std::vector<std::string> remove;
  static const std::regex kParams(R"(([0-9]+)\.json)");
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= stem.size() + 1 || name.compare(0, stem.size() + 1, stem + "_") != 0) continue;
    const std::string rest = name.substr(stem.size() + 1);
    const std::string path = dir + "/" + name;
    if (kept(path)) continue;
    if (rest == "overlay.png" || rest == "side.png" || rest == "keypoints.png" || rest == "scene.glb") {
      remove.push_back(path);
      continue;
    }
    std::smatch m;
    if (!std::regex_match(rest, m, kParams)) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(ReadFileToString(path, 16 << 20));
      if (!j.is_object() || j.value("schema", "") != "bodyfit-fit") continue;
    } catch (const std::exception&) {
      continue;
    }
    remove.push_back(path);
    for (const char* ext : {".glb", ".obj", ".ply"}) {
      const std::string mesh = dir + "/" + stem + "_" + m[1].str() + ext;
      if (!kept(mesh)) remove.push_back(mesh);
    }
  }
  for (const std::string& path : remove) fs::remove(path, ec);
}

// A warning when most of the confident keypoints of the chosen people lie outside the image:
// keypoints detected on an image of another size (a resized copy, another --image-size) are
// otherwise fitted without a word, or refused with "too few confident torso points".
std::optional<std::string> KeypointsOutsideImageWarning(const KeypointFile& file, const std::vector<int>& chosen,
                                                        int width, int height, double min_confidence,
                                                        const std::string& source) {
  int confident = 0, outside = 0;
  double max_x = 0.0, max_y = 0.0;
  for (int k : chosen) {
    const auto& points = file.people[k].keypoints.points;
    for (int i = 0; i < points.rows(); ++i) {
      if (!(points(i, 2) >= min_confidence) || points(i, 2) <= 0.0) continue;
      ++confident;
      const double x = points(i, 0), y = points(i, 1);
      max_x = std::max(max_x, x);
      max_y = std::max(max_y, y);
      // Pixel centres are at integers, so the image covers [-0.5, W - 0.5] x [-0.5, H - 0.5].
      outside += x < -0.5 || y < -0.5 || x > width - 0.5 || y > height - 0.5;
    }
  }
  if (confident == 0 || 2 * outside <= confident) return std::nullopt;
  std::ostringstream m;
  m << source << ": " << outside << " of " << confident << " confident keypoints lie outside the " << width << " x "
    << height << " image (largest x " << max_x << ", y " << max_y
    << "): are they from an image of another size? (give that image, or its size with --image-size)";
  return m.str();
}

}  // namespace

void ValidateFitCommand(FitCommandOptions* o) {
  BODYFIT_USAGE_CHECK(!(o->focal_given && o->fov_given)) << "--focal and --fov are exclusive";
  BODYFIT_USAGE_CHECK(o->principal_point.empty() || o->principal_point.size() == 2)
      << "--principal-point needs CX,CY";
  const int64_t max_pixels = static_cast<int64_t>(o->max_megapixels * 1e6);
  if (!o->image_size.empty()) {
    long long w = 0, h = 0;
    char x = 0;
    std::string rest;
    std::istringstream ss(o->image_size);
    BODYFIT_USAGE_CHECK((ss >> w >> x >> h) && !(ss >> rest) && (x == 'x' || x == 'X') && w > 0 && h > 0)
        << "--image-size '" << o->image_size << "': expected WxH, e.g. 1920x1080";
    BODYFIT_USAGE_CHECK(w <= max_pixels && h <= max_pixels && w * h <= max_pixels)
        << "--image-size '" << o->image_size << "': " << 1e-6 * static_cast<double>(w) * static_cast<double>(h)
        << " MP is over the limit of " << o->max_megapixels << " MP (raise it with --max-megapixels)";
    o->image_size_width = static_cast<int>(w);
    o->image_size_height = static_cast<int>(h);
  }
  if (!o->shard.empty()) {
    long i = -1, n = 0;
    char slash = 0;
    std::istringstream ss(o->shard);
    std::string rest;
    BODYFIT_USAGE_CHECK((ss >> i >> slash >> n) && slash == '/' && !(ss >> rest) && n > 0 && i >= 0 && i < n)
        << "--shard '" << o->shard << "': expected I/N with 0 <= I < N, e.g. 0/4";
  }
}

std::string ItemStem(const std::string& image_path, const std::string& keypoints_path) {
  std::string stem = std::filesystem::path(image_path.empty() ? keypoints_path : image_path).stem().string();
  const std::string suffix = "_keypoints";
  if (image_path.empty() && stem.size() > suffix.size() &&
      stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0)
    stem.resize(stem.size() - suffix.size());
  return stem;
}

FitContext MakeFitContext(const FitCommandOptions& o) {
  FitContext ctx;
  ctx.command = &o;
  ctx.model = std::make_shared<const BodyModel>(LoadBodyModel(o.model_path));
  ctx.options.min_confidence = o.min_confidence;
  ctx.options.init_weight = o.init_weight;
  ctx.options.init_unseen_weight = o.init_unseen_weight;
  ctx.options.prior_starts = o.starts;
  ctx.options.hypotheses.enabled = o.hypotheses == "on";
  ctx.options.flip = o.flip == "always" ? FlipMode::kAlways : o.flip == "never" ? FlipMode::kNever : FlipMode::kAuto;
  NamedPriorOptions prior_options;
  prior_options.file = o.prior_file;
  const NamedPrior prior = LoadNamedPosePrior(o.prior, o.assets, prior_options);
  ctx.prior = prior.name;
  ctx.options.pose_prior = prior.prior;
  for (FitStage& stage : ctx.options.stages) stage.pose_prior_weight *= o.prior_weight;
  if (o.lifter != "none")
    ctx.options.lifter =
        std::make_shared<const KeypointLifter>(KeypointLifter::Load(o.lifter == "auto" ? o.assets.lifter : o.lifter));
  ctx.options.Validate();
  if (!o.out_dir.empty()) {  // empty: the Python module's fit, which writes nothing
    namespace fs = std::filesystem;
    std::error_code ec;
    for (fs::path p = fs::absolute(o.out_dir, ec).lexically_normal(); !p.empty() && !fs::exists(p, ec);
         p = p.parent_path()) {
      ctx.created_out_dir = p.string();
      if (p == p.parent_path()) break;
    }
    fs::create_directories(o.out_dir, ec);
    BODYFIT_CHECK(fs::is_directory(o.out_dir)) << o.out_dir << ": cannot create output directory";
  }
  return ctx;
}

void RemoveCreatedOutDirIfEmpty(const FitContext& ctx) {
  namespace fs = std::filesystem;
  if (ctx.created_out_dir.empty()) return;
  std::error_code ec;
  const fs::path top = ctx.created_out_dir;
  for (fs::path p = fs::absolute(ctx.command->out_dir, ec).lexically_normal(); !p.empty(); p = p.parent_path()) {
    if (p.filename().empty()) p = p.parent_path();  // a trailing slash
    if (!fs::is_empty(p, ec) || ec || !fs::remove(p, ec)) return;
    if (p == top || p == p.parent_path()) return;
  }
}

PinholeCamera ItemCamera(const FitCommandOptions& o, int width, int height) {
  CameraOverrides camera_flags;
  camera_flags.intrinsics_path = o.intrinsics_path;
  camera_flags.intrinsics_json = o.intrinsics_json;
  camera_flags.focal_given = o.focal_given;
  camera_flags.focal = o.focal;
  camera_flags.fov_given = o.fov_given;
  camera_flags.fov_deg = o.fov_deg;
  camera_flags.principal_point = o.principal_point;
  PinholeCamera camera = ComposeCamera(width, height, camera_flags);
  if (camera_flags.HasFlags()) {
    try {
      CheckCamera(camera, camera_flags.FlagName());
    } catch (const Error& e) {
      throw UsageError(e.what());
    }
  }
  return camera;
}

KeypointFile ReadItemKeypoints(const FitCommandOptions& o, const std::string& image_path,
                               const std::string& keypoints_path, int width, int height) {
  ReadKeypointsOptions read_options;
  read_options.image = image_path.empty() ? "" : std::filesystem::path(image_path).filename().string();
  read_options.image_width = width;
  read_options.image_height = height;
  read_options.max_file_bytes = static_cast<uint64_t>(o.max_keypoint_mb * 1024 * 1024);
  return ReadKeypoints(keypoints_path, o.keypoint_format, read_options);
}

std::optional<InitEstimate> ItemInit(const FitCommandOptions& o, const std::string& stem, PinholeCamera* camera) {
  if (o.init_path.empty() && o.init_json.empty()) return std::nullopt;
  InitEstimate init = o.init_json.empty() ? ReadInitEstimate(o.init_path, o.init_key, stem, *camera)
                                          : ParseInitEstimate(o.init_json, o.init_path, o.init_key, stem, *camera);
  // The estimate's own focal (e.g. HMR2's, SMPLify's) becomes the camera's unless the user set one.
  const bool camera_given = o.focal_given || o.fov_given || !o.intrinsics_path.empty() || !o.intrinsics_json.empty();
  if (ApplyInitCamera(camera_given, camera, &init)) CheckCamera(*camera, o.init_path);
  return init;
}

std::vector<int> ChoosePeople(const FitCommandOptions& o, const KeypointFile& file, const std::string& keypoints_path,
                              std::vector<std::string>* messages) {
  std::vector<int> chosen;
  if (o.person >= 0) {
    BODYFIT_CHECK(o.person < static_cast<int>(file.people.size()))
        << keypoints_path << ": --person " << o.person << " but the file has " << file.people.size() << " people";
    chosen.push_back(o.person);
  } else {
    // A person whose keypoints equal an earlier chosen one's exactly is the same detection
    // written twice (a converter's or a hostile file's duplicate): fitted once, with a warning.
    int duplicates = 0, over_cap = 0;
    for (int i = 0; i < static_cast<int>(file.people.size()); ++i) {
      if (o.max_people > 0 && static_cast<int>(chosen.size()) >= o.max_people) {
        ++over_cap;
        continue;
      }
      const bool duplicate = std::any_of(chosen.begin(), chosen.end(), [&](int k) {
        return file.people[k].keypoints.points == file.people[i].keypoints.points;
      });
      if (duplicate)
        ++duplicates;
      else
        chosen.push_back(i);
    }
    if (duplicates > 0)
      messages->push_back(keypoints_path + ": " + std::to_string(duplicates) +
                          " people with the same keypoints as an earlier one skipped");
    if (over_cap > 0)
      messages->push_back(keypoints_path + ": " + std::to_string(file.people.size()) + " people, fitting the first " +
                          std::to_string(o.max_people) + " (--max-people); " + std::to_string(over_cap) + " skipped");
  }
  return chosen;
}

FitResult FitItemPerson(const FitContext& ctx, const FitInput& input, double elapsed_s) {
  const double timeout_s = ctx.command->item_timeout_s;
  if (timeout_s <= 0) return FitBody(*ctx.model, input, ctx.options);
  // The person's solver time ends with the item's (FitOptions::max_seconds bounds a fit).
  FitOptions bounded = ctx.options;
  bounded.max_seconds = std::min(bounded.max_seconds, std::max(0.01, timeout_s - elapsed_s));
  return FitBody(*ctx.model, input, bounded);
}

namespace {

ItemReport FitItemInto(const FitContext& ctx, const std::string& image_path, const std::string& keypoints_path,
                       OutputSet* out_set) {
  const auto t0 = std::chrono::steady_clock::now();
  const FitCommandOptions& o = *ctx.command;
  const BodyModel& model = *ctx.model;
  ItemReport report;
  report.image = image_path;
  report.keypoints = keypoints_path;
  report.stem = ItemStem(image_path, keypoints_path);

  // Image and its size.
  cv::Mat image;
  int width = 0, height = 0;
  if (!image_path.empty()) {
    BODYFIT_CHECK(FileExists(image_path)) << image_path << ": cannot open image";
    image = ReadImageWithinBudget(image_path, static_cast<int64_t>(o.max_megapixels * 1e6));
    width = image.cols;
    height = image.rows;
  }
  if (image.empty() && o.image_size_width > 0) {
    width = o.image_size_width;
    height = o.image_size_height;
  }
  BODYFIT_CHECK(width > 0 && height > 0) << "no image size: give --image or --image-size WxH";

  PinholeCamera camera = ItemCamera(o, width, height);
  const KeypointFile file = ReadItemKeypoints(o, image_path, keypoints_path, width, height);
  report.messages.insert(report.messages.end(), file.warnings.begin(), file.warnings.end());
  if (file.image_width > 0 && (file.image_width != width || file.image_height != height))
    report.messages.push_back(keypoints_path + ": the file's image is " + std::to_string(file.image_width) + " x " +
                              std::to_string(file.image_height) + ", the one fitted " + std::to_string(width) +
                              " x " + std::to_string(height) + " (keypoints of another image size?)");
  const std::optional<InitEstimate> init = ItemInit(o, report.stem, &camera);
  const std::vector<int> chosen = ChoosePeople(o, file, keypoints_path, &report.messages);
  report.people = static_cast<int>(chosen.size());
  if (const auto warning =
          KeypointsOutsideImageWarning(file, chosen, width, height, ctx.options.min_confidence, keypoints_path))
    report.messages.push_back(*warning);
  const auto finish = [&](const std::string& status) {
    report.status = status;
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
  };
  if (chosen.empty()) {
    if (o.person < 0) RemoveStaleItemFiles(o.out_dir, report.stem, {});  // an earlier run's people are gone
    report.error = keypoints_path + ": nobody in the file";
    return finish("nothing fitted");
  }

  std::vector<FitInput> inputs(chosen.size());
  std::vector<FitResult> results(chosen.size());
  double error_sum = 0.0;
  int optimiser_failed = 0;
  std::string optimiser_message;
  OutputSet& outputs = *out_set;
  std::vector<std::pair<std::string, std::string>> params_files;  // final path, JSON: staged last
  std::vector<ScenePerson> scene;  // the fitted people, for <stem>_scene.glb
  for (size_t n = 0; n < chosen.size(); ++n) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.item_timeout_s > 0 && elapsed > o.item_timeout_s) {
      std::ostringstream message;
      message << keypoints_path << ": --item-timeout " << o.item_timeout_s << " s reached after " << n << " of "
              << chosen.size() << " people; " << chosen.size() - n << " skipped";
      report.messages.push_back(message.str());
      for (size_t m = n; m < chosen.size(); ++m) inputs[m].keypoints = file.people[chosen[m]].keypoints.points;
      for (size_t m = n; m < chosen.size(); ++m) inputs[m].camera = camera;
      break;
    }
    const PersonKeypoints& person = file.people[chosen[n]];
    FitInput& input = inputs[n];
    input.keypoints = person.keypoints.points;
    input.camera = camera;
    if (init) {
      input.init = &init->params;
      input.init_has_translation = init->has_translation;
    }
    results[n] = FitItemPerson(ctx, input, elapsed);
    const FitResult& r = results[n];
    if (!r.ok) {
      report.messages.push_back(keypoints_path + ": person " + std::to_string(chosen[n]) + " skipped: " + r.message);
      const bool all_failed = !r.attempts.empty() && std::all_of(r.attempts.begin(), r.attempts.end(),
                                                                  [](const FitAttempt& a) { return a.failed; });
      if (all_failed && optimiser_failed++ == 0)
        optimiser_message = keypoints_path + ": person " + std::to_string(chosen[n]) + ": " + r.message;
      continue;
    }
    for (const std::string& w : r.warnings)
      report.messages.push_back(keypoints_path + ": person " + std::to_string(chosen[n]) + ": " + w);
    FitRecordInfo info;
    info.model_id = model.id;
    info.model_path = o.model_path;
    info.image_path = image_path;
    info.keypoints_path = keypoints_path;
    info.prior = ctx.prior;
    info.person_index = chosen[n];
    info.person_id = person.id;
    const std::string base = o.out_dir + "/" + report.stem + "_" + std::to_string(chosen[n]);
    params_files.emplace_back(base + ".json", FitResultToJson(r, input, info).dump(2) + "\n");
    scene.push_back(MakeScenePerson(r, info, static_cast<int>(n)));
    WritePersonMeshes(o, model, r, input, scene.back(), base, &outputs);
    ++report.fitted;
    error_sum += r.mean_error_px;
    char line[512];
    std::snprintf(line, sizeof(line), "person %d: mean error %.2f px, %.1f ms, %s -> %s.json", chosen[n],
                  r.mean_error_px, 1e3 * r.seconds, r.flip_decision.c_str(), base.c_str());
    report.person_lines.push_back(line);
  }
  std::vector<DrawnPerson> drawn;
  for (size_t n = 0; n < chosen.size(); ++n) drawn.push_back({&inputs[n], &results[n]});
  if (report.fitted == 0 && optimiser_failed > 0) {
    report.error = optimiser_message;  // nothing written: the outputs are discarded
    return finish("failed");
  }
  const std::string base = o.out_dir + "/" + report.stem;
  if (!o.no_debug_image)
    WritePng(outputs.Stage(base + "_keypoints.png"), DrawKeypointDebug(image, drawn, ctx.options.min_confidence));
  if (report.fitted > 0) {
    OverlayOptions overlay;
    overlay.min_confidence = ctx.options.min_confidence;
    if (!o.no_overlay) WritePng(outputs.Stage(base + "_overlay.png"), RenderOverlay(image, model, drawn, overlay));
    if (!o.no_side_view) WritePng(outputs.Stage(base + "_side.png"), RenderSideView(model, drawn, overlay));
    if (!o.no_gltf) WriteSceneGlb(outputs.Stage(base + "_scene.glb"), model, scene, camera);
  }
  for (const auto& [path, json] : params_files) WriteFileAtomically(outputs.Stage(path), json);
  const std::vector<std::string> written = outputs.FinalPaths();
  outputs.Commit();
  if (o.person < 0) RemoveStaleItemFiles(o.out_dir, report.stem, written);
  if (report.fitted > 0) {
    report.mean_error_px = error_sum / report.fitted;
    return finish("ok");
  }
  report.error = "no person could be fitted";
  return finish("nothing fitted");
}

}  // namespace

ItemReport FitItem(const FitContext& ctx, const std::string& image_path, const std::string& keypoints_path) {
  OutputSet outputs;  // removes whatever was staged if this throws
  try {
    return FitItemInto(ctx, image_path, keypoints_path, &outputs);
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    throw Error(outputs.WithFinalPaths(e.what()));  // name out/x.glb, not its staging name
  }
}

}  // namespace bodyfit
