// SPDX-License-Identifier: MIT
// One item of `bodyfit fit`: an image (or only its size) and its keypoint file -> every person's
// parameters JSON, .glb (and .obj/.ply), the overlay, side view and debug drawing. Used by the
// single-image command and by batch mode (app/batch.h), which runs items on several threads: an
// item only reads the shared FitContext.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bodyfit/core/asset_paths.h"
#include "bodyfit/fit/fit_options.h"
#include "bodyfit/fit/fitter.h"
#include "bodyfit/geometry/camera.h"
#include "bodyfit/io/init_params.h"
#include "bodyfit/keypoints/keypoints.h"
#include "bodyfit/model/body_model.h"

namespace bodyfit {

struct FitCommandOptions {
  // Single mode.
  std::string image_path;
  std::string keypoints_path;
  // Batch mode: a folder of images (with --keypoints a folder or one file for all), or a list.
  std::string images_dir;
  std::string list_path;
  int jobs = 0;  // 0: all cores; more than the machine's hardware threads are clamped to those
  std::string shard;  // "I/N"
  bool overwrite = false;
  // Per item: once this many seconds have passed, the people not yet started are skipped (with a
  // message), and each person's solver time is capped at what is left (FitOptions::max_seconds),
  // so an item ends within about this time plus its pictures. 0: no limit beyond max_seconds
  // (5 s) per person and --max-people people.
  double item_timeout_s = 0.0;

  std::string out_dir;
  std::string keypoint_format = "auto";
  std::string model_path;
  int person = -1;
  // People fitted per image: the first max_people of the file (0: all); the rest are skipped
  // with a warning. 100 bounds a file with thousands of (duplicate) annotations.
  int max_people = 100;
  // Pixel budget for a photo (--max-megapixels), checked on the file header before decoding,
  // and for --image-size.
  double max_megapixels = 100.0;
  // Largest keypoint file read (--max-keypoint-mb, MiB): the JSON is parsed in memory, about 8
  // bytes of RAM per byte of file (64 MiB: 563 MB), so 32 keeps a run under 500 MB; COCO val2017's
  // person_keypoints file (10 MB) fits, train2017's (238 MB) needs the limit raised.
  double max_keypoint_mb = 32.0;
  double min_confidence = 0.1;
  double focal = 0.0;
  double fov_deg = 0.0;
  std::vector<double> principal_point;
  std::string intrinsics_path;
  std::string image_size;
  std::string init_path;
  // The Python module's camera= and init= dicts: JSON text used instead of reading --intrinsics /
  // --init (whose paths then only name the source in messages).
  std::string intrinsics_json;
  std::string init_json;
  std::string init_key;
  double init_weight = FitOptions().init_weight;              // anchor where the keypoints see a joint
  double init_unseen_weight = FitOptions().init_unseen_weight;  // ... and where they do not
  std::string flip = "auto";
  std::string hypotheses = "on";  // on | off: FitOptions::hypotheses.enabled
  int starts = FitOptions().prior_starts;  // extra starts from the prior's typical poses
  std::string prior = "auto";  // auto | posendf | posendf-open | gmm | l2 | none
  double prior_weight = 1.0;   // multiplies every stage's pose-prior weight (--prior-weight)
  std::string lifter = "auto";  // auto (the shipped assets/lifter/lifter_default.blf), none, or a .blf file
  std::string prior_file;      // weights file; default: the prior's file in `assets`
  AssetPaths assets;           // the shipped files (main resolves them once)
  bool no_debug_image = false;
  bool no_gltf = false;
  bool gltf_baked_mesh = false;
  bool no_overlay = false;
  bool no_side_view = false;
  std::string mesh_format;  // "", "obj" or "ply"
  std::string mesh_frame = "camera";  // "camera" or "y-up" (io/mesh_io.h MeshFrame)
  bool quiet = false;
  // Sequence mode (app/sequence.h): a folder or list of per-frame keypoint files, or one COCO file
  // with frame ids; people are tracked and each track fitted as a motion at `fps`.
  std::string sequence_path;
  double fps = 30.0;

  // Filled by ValidateFitCommand from the strings above.
  int image_size_width = 0, image_size_height = 0;  // --image-size, 0 if not given
  bool focal_given = false, fov_given = false;
};

// Checks the options that need no file: exclusive and dependent options, --image-size syntax
// and pixel budget, --shard syntax. Fills the parsed fields. Throws UsageError (exit 2).
void ValidateFitCommand(FitCommandOptions* o);

// Read-only state shared by all items of a run.
struct FitContext {
  const FitCommandOptions* command = nullptr;
  std::shared_ptr<const BodyModel> model;
  FitOptions options;
  std::string prior;  // the prior in use: "posendf", "posendf-open", "gmm", "gmm-open", "l2" or "none"
  // The outermost folder of --out that MakeFitContext created ("" when --out existed), so that a
  // failed run can remove what it made (RemoveCreatedOutDirIfEmpty).
  std::string created_out_dir;
};

// Loads the model and prior, builds the fit options and creates --out (with its parents). Throws
// Error on bad options or files.
FitContext MakeFitContext(const FitCommandOptions& o);

// Removes --out and the parents MakeFitContext created, as far as they are empty: a failed run
// leaves no empty output folder behind. Folders that existed before, or hold a file, stay.
void RemoveCreatedOutDirIfEmpty(const FitContext& ctx);

struct ItemReport {
  std::string image;
  std::string keypoints;
  std::string stem;
  std::string status;  // "ok", "nothing fitted", "failed", "done before" (resume)
  std::string previous_status;  // for "done before": the recorded status ("ok" or "nothing fitted")
  int people = 0;      // people chosen in the file
  int fitted = 0;
  double mean_error_px = 0.0;  // over fitted people
  double seconds = 0.0;
  std::string error;   // why it failed / why nothing was fitted
  std::vector<std::string> messages;  // warnings and skipped people, one line each
  std::vector<std::string> person_lines;  // "person 0: mean error ..." lines
};

// The steps of an item that need no image and write nothing, in the order FitItem runs them (the
// Python module's fit, python/src/fit_binding.cc, calls them too).
//
// The camera of a width x height image: the intrinsics (file or text) or the default for the size,
// then --focal / --fov / --principal-point (out of range: UsageError).
PinholeCamera ItemCamera(const FitCommandOptions& o, int width, int height);
// The keypoint file, within --max-keypoint-mb; a COCO file's image is chosen by `image_path`'s name.
KeypointFile ReadItemKeypoints(const FitCommandOptions& o, const std::string& image_path,
                               const std::string& keypoints_path, int width, int height);
// The --init estimate (file or text; nullopt without one), read for the item `stem`; its own focal
// length becomes `camera`'s unless the camera was given.
std::optional<InitEstimate> ItemInit(const FitCommandOptions& o, const std::string& stem, PinholeCamera* camera);
// The indices of the people to fit: --person, else the first --max-people, skipping people whose
// keypoints equal an earlier one's; one line per group skipped goes to `messages`.
std::vector<int> ChoosePeople(const FitCommandOptions& o, const KeypointFile& file, const std::string& keypoints_path,
                              std::vector<std::string>* messages);
// FitBody with ctx.options; with --item-timeout the solver time is capped at what is left of it
// after `elapsed_s` seconds of the item.
FitResult FitItemPerson(const FitContext& ctx, const FitInput& input, double elapsed_s);

// Output stem of an item: the image's stem, else the keypoint file's without "_keypoints".
std::string ItemStem(const std::string& image_path, const std::string& keypoints_path);

// Fits one item and writes its outputs into ctx.command->out_dir (per person <stem>_<N>.json and
// .glb (.obj/.ply); per photo <stem>_scene.glb with every fitted person and the camera, and the
// pictures). Throws Error for bad input (the
// caller decides whether that ends the run); a valid file with nobody fittable gives status
// "nothing fitted"; if nobody was fitted because the optimiser failed (Ceres FAILURE in every
// attempt, e.g. a body behind the camera or a normalised K) the status is "failed" with the
// reason. The item's files (parameter JSONs, meshes, pictures) are written under staging names
// and renamed into place together at the end, the parameter JSONs last (core/file.h OutputSet):
// a failure leaves none of them. Unless --person is given, files of an earlier run with the same
// stem that this run did not write (<stem>_<N>.json, if it is a bodyfit parameter file, with its
// .glb/.obj/.ply; <stem>_{overlay,side,keypoints}.png, <stem>_scene.glb) are removed after the
// rename.
ItemReport FitItem(const FitContext& ctx, const std::string& image_path, const std::string& keypoints_path);

}  // namespace bodyfit
