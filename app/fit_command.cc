// SPDX-License-Identifier: MIT
// `bodyfit fit`: fit every person of a keypoint file, write DIR/<stem>_<person>.json, the body as
// DIR/<stem>_<person>.glb (and .obj/.ply on request), DIR/<stem>_scene.glb (every person and the
// camera), DIR/<stem>_overlay.png (all people over the photo), DIR/<stem>_side.png (side view)
// and a debug drawing DIR/<stem>_keypoints.png.
// With --images DIR or --list FILE it runs in batch mode (app/batch.h).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>

#include "batch.h"
#include "bodyfit/core/error.h"
#include "bodyfit/prior/named_prior.h"
#include "commands.h"
#include "fit_item.h"
#include "sequence.h"

namespace bodyfit {
namespace {

// A CLI11 check that the value is a finite number in [lo, hi] (lo_open / hi_open: exclusive).
// CLI::Range lets NaN through (every comparison with NaN is false).
CLI::Validator FiniteIn(double lo, double hi, bool lo_open = false, bool hi_open = false) {
  std::ostringstream desc;
  desc << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  const std::string range = desc.str();
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0.0;
        size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (used != text.size() || !std::isfinite(v)) return "'" + text + "' is not a finite number";
        if ((lo_open ? v <= lo : v < lo) || (hi_open ? v >= hi : v > hi)) return text + " is outside " + range;
        return std::string();
      },
      "NUMBER in " + range);
}

// A CLI11 check that the value is a whole number >= lo (CLI::NonNegativeNumber's message prints
// DBL_MAX in full).
CLI::Validator IntAtLeast(long lo) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        long v = 0;
        size_t used = 0;
        try {
          v = std::stol(text, &used);
        } catch (const std::exception&) {
          return "'" + text + "' is not a whole number";
        }
        if (used != text.size()) return "'" + text + "' is not a whole number";
        if (v < lo) return text + " is below " + std::to_string(lo);
        return std::string();
      },
      "INT >= " + std::to_string(lo));
}

int RunFit(FitCommandOptions& o) {
  ValidateFitCommand(&o);
  if (!o.sequence_path.empty()) return RunSequence(o);
  if (!o.images_dir.empty() || !o.list_path.empty()) {
    BODYFIT_USAGE_CHECK(o.image_path.empty()) << "--image cannot be combined with --images or --list";
    BODYFIT_USAGE_CHECK(o.images_dir.empty() || o.list_path.empty()) << "--images and --list are exclusive";
    return RunBatch(o);
  }
  BODYFIT_USAGE_CHECK(!o.keypoints_path.empty()) << "fit: --keypoints is required (or --images/--list for batch mode)";
  BODYFIT_USAGE_CHECK(o.shard.empty()) << "--shard needs batch mode (--images or --list)";
  const FitContext ctx = MakeFitContext(o);
  ItemReport r;
  try {
    r = FitItem(ctx, o.image_path, o.keypoints_path);
  } catch (...) {
    RemoveCreatedOutDirIfEmpty(ctx);  // no empty --out left by a failed run
    throw;
  }
  if (r.status != "ok") RemoveCreatedOutDirIfEmpty(ctx);
  for (const std::string& m : r.messages) std::cerr << "bodyfit: warning: " << m << "\n";
  if (r.status == "failed")
    std::cerr << "bodyfit: error: " << r.error << "\n";
  else if (r.status != "ok")
    std::cerr << "bodyfit: " << r.error << "\n";
  if (!o.quiet) {
    for (const std::string& line : r.person_lines) std::printf("%s\n", line.c_str());
    std::printf("fitted %d of %d people in %.2f s\n", r.fitted, r.people, r.seconds);
  }
  return r.status == "ok" ? kExitOk : r.status == "failed" ? kExitBadInput : kExitNothingDone;
}

}  // namespace

void RegisterFitCommand(CLI::App* app, CommandRunner* runner, const AssetPaths& assets) {
  auto o = std::make_shared<FitCommandOptions>();
  o->model_path = assets.body_model;
  o->assets = assets;
  CLI::App* cmd = app->add_subcommand("fit", "Fit a 3D body to each person of a keypoint file (or a folder of them)");
  cmd->add_option("--image", o->image_path, "Photo (its size sets the default camera)");
  cmd->add_option("--keypoints", o->keypoints_path,
                  "Keypoint JSON (OpenPose, COCO, COCO list, MediaPipe); in batch mode a folder or one file");
  cmd->add_option("--out", o->out_dir, "Output directory")->required();
  cmd->add_option("--images", o->images_dir, "Batch: folder of images, paired with --keypoints (see README)");
  cmd->add_option("--list", o->list_path, "Batch: file with one 'IMAGE KEYPOINTS' pair per line");
  cmd->add_option("--jobs", o->jobs, "Batch: parallel items (0: all cores; at most the machine's hardware threads)")
      ->check(IntAtLeast(0))
      ->capture_default_str();
  cmd->add_option("--item-timeout", o->item_timeout_s,
                  "Seconds per item (image): caps each person's solver time at what is left and skips the people "
                  "not yet started (0: none)")
      ->check(FiniteIn(0, 1e9))
      ->capture_default_str();
  cmd->add_option("--sequence", o->sequence_path,
                  "Video: a folder of per-frame keypoint files (NAME_<frame>_keypoints.json), a list of them, or a "
                  "COCO file with one image per frame; people are tracked and fitted as motions (README \"Video\"; "
                  "--images DIR: the frames' images, for their size)");
  cmd->add_option("--fps", o->fps, "Sequence: the video's frame rate, written into the motion files")
      ->check(FiniteIn(0, 1e4, /*lo_open=*/true))
      ->capture_default_str();
  cmd->add_option("--shard", o->shard, "Batch: process the items with index % N == I (I/N, e.g. 0/4)");
  cmd->add_flag("--overwrite", o->overwrite, "Batch: redo items that are already finished");
  cmd->add_option("--keypoint-format", o->keypoint_format, "Force a keypoint format")
      ->check(CLI::IsMember({"auto", "openpose", "coco", "coco-list", "mediapipe"}))
      ->capture_default_str();
  cmd->add_option("--model", o->model_path, "Body model file (.bfm or SMPL-family .npz)")->capture_default_str();
  cmd->add_option("--person", o->person, "Fit only this person (0-based index in the file)")
      ->check(IntAtLeast(0));
  cmd->add_option("--max-people", o->max_people, "Fit at most the first N people of a file (0: all)")
      ->check(IntAtLeast(0))
      ->capture_default_str();
  cmd->add_option("--max-megapixels", o->max_megapixels,
                  "Refuse photos (checked on the header, before decoding) and --image-size above this size")
      ->check(FiniteIn(0, 1e4, /*lo_open=*/true))
      ->capture_default_str();
  cmd->add_option("--max-keypoint-mb", o->max_keypoint_mb, "Refuse keypoint files larger than this (MiB)")
      ->check(FiniteIn(0, 1e6, /*lo_open=*/true))
      ->capture_default_str();
  cmd->add_option("--min-confidence", o->min_confidence, "Ignore keypoints below this confidence")
      ->check(FiniteIn(0, 1))
      ->capture_default_str();
  cmd->add_option("--focal", o->focal, "Focal length in px (default: max(width, height))")
      ->check(FiniteIn(0, 1e9, /*lo_open=*/true));
  cmd->add_option("--fov", o->fov_deg, "Horizontal field of view in degrees (instead of --focal)")
      ->check(FiniteIn(0, 179, /*lo_open=*/true, /*hi_open=*/true));
  cmd->add_option("--principal-point", o->principal_point, "CX,CY in px (default: image centre)")
      ->delimiter(',')
      ->check(FiniteIn(-1e9, 1e9));
  cmd->add_option("--intrinsics", o->intrinsics_path, "JSON with fx, fy, cx, cy or K (3x3)");
  cmd->add_option("--image-size", o->image_size, "WxH when there is no --image");
  cmd->add_option("--init", o->init_path,
                  "Initial estimate: JSON or .npz from HMR2/4D-Humans, SPIN, CLIFF, SMPLer-X, SMPLify or bodyfit (README)");
  cmd->add_option("--init-key", o->init_key, "Member of the --init JSON to read (e.g. spin_static_fit)");
  cmd->add_option("--init-weight", o->init_weight,
                  "Weight of the soft anchor to --init on the shape and on each joint the keypoints see")
      ->check(FiniteIn(0, 1e9))
      ->capture_default_str();
  cmd->add_option("--init-unseen-weight", o->init_unseen_weight,
                  "Weight of the anchor to --init on each joint no keypoint sees (an occluded limb, the wrists)")
      ->check(FiniteIn(0, 1e9))
      ->capture_default_str();
  cmd->add_option("--starts", o->starts,
                  "Also fit from this many typical poses of the prior (GMM means); best energy wins. 0: faster, "
                  "rest pose only")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  cmd->add_option("--hypotheses", o->hypotheses,
                  "Limb-depth hypotheses: each limb mirrored in depth (same 2D points) and the torso lean "
                  "tried before the last stage, best kept (README \"Fitting\"); off: about 2x faster")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--flip", o->flip, "Front/back test")->check(CLI::IsMember({"auto", "always", "never"}))->capture_default_str();
  cmd->add_option("--lifter", o->lifter,
                  "Keypoint lifter: auto (the shipped assets/lifter/lifter_default.blf), none (the search from the "
                  "rest pose and the prior's poses, as before 2026-12-21), or a .blf file; its estimate of the pose "
                  "from the keypoints is refined (README \"Fitting\"); ignored with --init")
      ->capture_default_str();
  cmd->add_option("--prior", o->prior,
                  "Pose prior: auto (gmm, else posendf, else l2: the best shipped), posendf (non-commercial "
                  "default weights), posendf-open (weights without non-commercial data), gmm (8-component "
                  "Gaussian mixture, SMPLify-style, non-commercial), gmm-open (the same without non-commercial "
                  "data), l2, none")
      ->check(CLI::IsMember(PosePriorNames()))
      ->capture_default_str();
  cmd->add_option("--prior-weight", o->prior_weight,
                  "Multiply every stage's pose-prior weight (README \"Fitting\": the schedule); > 1 trusts the "
                  "prior more than the points")
      ->check(FiniteIn(0, 1e6))
      ->capture_default_str();
  cmd->add_option("--prior-file", o->prior_file,
                  "Weights for --prior posendf / posendf-open (.bpn) or gmm / gmm-open (.json); defaults "
                  "assets/prior/posendf_default.bpn, posendf_open.bpn, gmm8.json, gmm8_open.json");
  cmd->add_flag("--no-debug-image", o->no_debug_image, "Do not write <stem>_keypoints.png");
  cmd->add_flag("--no-gltf", o->no_gltf, "Do not write <stem>_<person>.glb and <stem>_scene.glb");
  cmd->add_flag("--gltf-baked-mesh", o->gltf_baked_mesh,
                "Also put the posed mesh as a static node in the .glb (besides the skinned one)");
  cmd->add_flag("--no-overlay", o->no_overlay, "Do not write <stem>_overlay.png");
  cmd->add_flag("--no-side-view", o->no_side_view, "Do not write <stem>_side.png");
  cmd->add_option("--mesh-format", o->mesh_format,
                  "Also write <stem>_<person>.obj or .ply (posed mesh, metres; frame: --mesh-frame)")
      ->check(CLI::IsMember({"obj", "ply"}));
  cmd->add_option("--mesh-frame", o->mesh_frame,
                  "Frame of the .obj/.ply: camera (OpenCV: x right, y down, z forward, as joints_3d) or y-up "
                  "(x right, y up, camera looking down -z: the .glb's frame, for Y-up viewers)")
      ->check(CLI::IsMember({"camera", "y-up"}))
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet,
                "No progress or per-person lines; warnings and each failed item's error still go to stderr");
  cmd->callback([o, cmd, runner] {
    o->focal_given = cmd->count("--focal") > 0;
    o->fov_given = cmd->count("--fov") > 0;
    *runner = [o] { return RunFit(*o); };
  });
}

}  // namespace bodyfit
