// SPDX-License-Identifier: MIT
// One item of `bodyfit fit`: an image (or only its size) and its keypoint file -> every person's
// parameters JSON, .glb (and .obj/.ply), the overlay, side view and debug drawing. Used by the
// single-image command and by batch mode (app/batch.h), which runs items on several threads: an
// item only reads the shared FitContext.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bodyfit/fit/fit_options.h"
#include "bodyfit/model/body_model.h"

namespace bodyfit {

struct FitCommandOptions {
  // Single mode.
  std::string image_path;
  std::string keypoints_path;
  // Batch mode: a folder of images (with --keypoints a folder or one file for all), or a list.
  std::string images_dir;
  std::string list_path;
  int jobs = 0;  // 0: all cores
  std::string shard;  // "I/N"
  bool overwrite = false;

  std::string out_dir;
  std::string keypoint_format = "auto";
  std::string model_path;
  int person = -1;
  int max_people = 0;
  double min_confidence = 0.1;
  double focal = 0.0;
  double fov_deg = 0.0;
  std::vector<double> principal_point;
  std::string intrinsics_path;
  std::string image_size;
  std::string init_path;
  std::string init_key;
  double init_weight = 10.0;
  std::string flip = "auto";
  int starts = FitOptions().prior_starts;  // extra starts from the prior's typical poses
  std::string prior = "auto";  // auto | posendf | posendf-open | gmm | l2 | none
  std::string prior_file;      // Pose-NDF weights (.bpn); default DefaultPoseNdfPath()
  bool no_debug_image = false;
  bool no_gltf = false;
  bool gltf_baked_mesh = false;
  bool no_overlay = false;
  bool no_side_view = false;
  std::string mesh_format;  // "", "obj" or "ply"
  bool quiet = false;
};

// Read-only state shared by all items of a run.
struct FitContext {
  const FitCommandOptions* command = nullptr;
  std::shared_ptr<const BodyModel> model;
  FitOptions options;
  std::string prior;  // the prior in use: "posendf", "posendf-open", "gmm", "gmm-open", "l2" or "none"
};

// Loads the model and prior and builds the fit options. Throws Error on bad options or files.
FitContext MakeFitContext(const FitCommandOptions& o);

struct ItemReport {
  std::string image;
  std::string keypoints;
  std::string stem;
  std::string status;  // "ok", "nothing fitted", "failed", "done before" (resume)
  int people = 0;      // people chosen in the file
  int fitted = 0;
  double mean_error_px = 0.0;  // over fitted people
  double seconds = 0.0;
  std::string error;   // why it failed / why nothing was fitted
  std::vector<std::string> messages;  // warnings and skipped people, one line each
  std::vector<std::string> person_lines;  // "person 0: mean error ..." lines
};

// Output stem of an item: the image's stem, else the keypoint file's without "_keypoints".
std::string ItemStem(const std::string& image_path, const std::string& keypoints_path);

// Fits one item and writes its outputs into ctx.command->out_dir. Throws Error for bad input (the
// caller decides whether that ends the run); a valid file with nobody fittable gives status
// "nothing fitted".
ItemReport FitItem(const FitContext& ctx, const std::string& image_path, const std::string& keypoints_path);

}  // namespace bodyfit
