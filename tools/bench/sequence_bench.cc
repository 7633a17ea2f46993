// SPDX-License-Identifier: MIT
// Sequence benchmark (README "Video"): held-out mocap clips (every frame of the pose-set test
// takes, build/pose_sets/pose_clips_test.bps) at the video rate, each on a random shape, seen by
// one look-at camera, rendered to detector-like keypoints per frame (the hard suite's detector
// condition) with points missing for a few frames and whole frames missing; fitted frame by frame
// (the single-image fit) and as a sequence (fit/sequence.h). Reports PA-MPJPE, the acceleration
// error and the CPU time per frame of both.
//
//   sequence_bench [--clips FILE] [--set tune|report] [--num-clips N] [--frames 300] [--fps 30]
//                  [--seed S] [--prior gmm] [--baseline 1|0] [--starts N] [--hypotheses 1|0]
//                  [--json FILE] [temporal weights]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <optional>
#include <set>

#include "bench_poses.h"
#include "bodyfit/core/asset_paths.h"
#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/fit/bench_metrics.h"
#include "bodyfit/fit/lifter.h"
#include "bodyfit/fit/sequence.h"
#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/keypoints/layouts.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/lbs.h"
#include "bodyfit/motion/pose_set.h"
#include "bodyfit/prior/named_prior.h"
#include "hard_cases.h"

namespace bodyfit {
namespace {

struct Args {
  std::string clips_file = "build/pose_sets/pose_clips_test.bps";
  std::string set = "report";
  std::string prior = "gmm";
  std::string json_out;
  int num_clips = 3;
  int frames = 300;
  double fps = 30.0;
  unsigned seed = 1;
  bool baseline = true;
  int starts = FitOptions().prior_starts;  // of the single-image fits (per frame and cold)
  bool hypotheses = true;
  std::string lifter = "none";  // the single-image fits' keypoint lifter: none, auto (the shipped one) or a .blf
  bool verbose = false;
  // Dropouts: each limb point (elbows, wrists, knees, ankles) starts missing for 3-10 frames with
  // this probability per frame; each frame is missing with frame_drop.
  double point_drop = 0.01;
  double frame_drop = 0.02;
  SequenceOptions sequence;
};

// A clip of the video: the true body per frame (camera frame) and the keypoints (frames missing:
// `present` false).
struct Video {
  std::string name;
  PinholeCamera camera;
  std::vector<BodyParams> truth;
  std::vector<Keypoints25> keypoints;
  std::vector<bool> present;
};

// Clips of the set with enough frames at the video rate, one per take, in a seeded order.
std::vector<int> PickClips(const PoseSet& set, const Args& a, const std::vector<std::vector<int>>& records) {
  std::vector<int> candidates;
  for (size_t c = 0; c < set.clips.size(); ++c) {
    const PoseSetClip& clip = set.clips[c];
    if (clip.split != Split::kTest || (a.set == "tune") != InTuneSet(set, clip)) continue;
    const int step = std::max(1, static_cast<int>(std::lround(clip.fps / a.fps)));
    if (static_cast<int>(records[c].size()) >= a.frames * step) candidates.push_back(static_cast<int>(c));
  }
  std::mt19937_64 rng(a.seed);
  std::shuffle(candidates.begin(), candidates.end(), rng);
  std::vector<int> picked;
  std::set<std::string> takes;
  for (int c : candidates) {
    if (static_cast<int>(picked.size()) >= a.num_clips) break;
    if (takes.insert(set.sources[set.clips[c].source].name + "/" + set.clips[c].take).second) picked.push_back(c);
  }
  return picked;
}

Video MakeVideo(const BodyModel& model, const Body25ModelPoints& points, const PoseSet& set, int clip,
                const std::vector<int>& records, const Args& a, std::mt19937_64* rng) {
  const PoseSetClip& c = set.clips[clip];
  const int step = std::max(1, static_cast<int>(std::lround(c.fps / a.fps)));
  Video v;
  v.name = set.sources[c.source].name + "/" + c.name;
  std::normal_distribution<double> normal(0.0, 1.0);
  BodyParams body;
  for (double& b : body.betas) b = 0.7 * normal(*rng);
  // The camera around the first frame's body, heading removed (the pose set's tilt); later frames
  // turn with the mocap root. The clips carry no root translation: the body moves in place.
  const PoseRecord& r0 = set.poses[records[0]];
  const Eigen::Matrix3d tilt0 = RecordTilt(r0);
  const Eigen::Matrix3d unheading = tilt0 * RecordQuaternion(r0, 0).toRotationMatrix().transpose();
  BodyParams first = body;
  RecordJointRotations(r0, first.body_pose.data());
  const Eigen::Vector3d w0 = RotationMatrixToAngleAxis(tilt0);
  first.global_orient = {w0.x(), w0.y(), w0.z()};
  const LookAtView view = SampleLookAtView(model, first, LookAtCameraOptions(), rng);
  v.camera = view.camera;
  const HardCondition detector = AllConditions()[0];
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::array<int, 25> missing_until{};
  missing_until.fill(-1);
  const int limb_points[] = {body25::kLElbow, body25::kRElbow, body25::kLWrist, body25::kRWrist,
                             body25::kLKnee,  body25::kRKnee,  body25::kLAnkle, body25::kRAnkle};
  for (int k = 0; k < a.frames; ++k) {
    const PoseRecord& r = set.poses[records[k * step]];
    BodyParams t = body;
    RecordJointRotations(r, t.body_pose.data());
    const Eigen::Vector3d w =
        RotationMatrixToAngleAxis(view.cam_from_world * unheading * RecordQuaternion(r, 0).toRotationMatrix());
    t.global_orient = {w.x(), w.y(), w.z()};
    t.transl = view.params.transl;
    DetectorKeypoints d = DetectorLikeKeypoints(model, points, t, v.camera, detector.detector, rng);
    for (int p : limb_points) {
      if (k > missing_until[p] && unit(*rng) < a.point_drop) missing_until[p] = k + 2 + static_cast<int>(8 * unit(*rng));
      if (k <= missing_until[p]) d.keypoints(p, 2) = 0.0;
    }
    for (int p = 0; p < 25; ++p) {  // a detector sees nothing outside the picture
      const double x = d.keypoints(p, 0), y = d.keypoints(p, 1);
      if (x < 0 || y < 0 || x > v.camera.width - 1 || y > v.camera.height - 1) d.keypoints(p, 2) = 0.0;
    }
    v.truth.push_back(t);
    v.keypoints.push_back(d.keypoints);
    v.present.push_back(k == 0 || unit(*rng) >= a.frame_drop);
  }
  return v;
}

// Joints per frame (nullopt where not fitted).
using JointTrack = std::vector<std::optional<Joints24>>;

struct Metrics {
  std::vector<double> pa12, pa24, accel, root_accel, true_accel;
  double cpu_s = 0.0;
  int frames = 0, cold_fits = 0, retries = 0, failed = 0;
};

// Acceleration error over the frames where the method fitted t-1, t, t+1 and so did `other` (the
// same triples for both methods): pelvis-centred joints (mm/frame^2, mean over the 24 joints) and
// the pelvis itself.
void AddAccel(const JointTrack& fit, const JointTrack& other, const std::vector<Joints24>& truth, Metrics* m) {
  for (size_t t = 1; t + 1 < truth.size(); ++t) {
    bool ok = true;
    for (size_t u = t - 1; u <= t + 1; ++u) ok = ok && fit[u] && other[u];
    if (!ok) continue;
    auto accel = [&](const Joints24& a, const Joints24& b, const Joints24& c, bool centred) {
      Joints24 x = a - 2 * b + c;
      const Eigen::RowVector3d pelvis = x.row(0);
      if (centred) x.rowwise() -= pelvis;
      return x;
    };
    const Joints24 af = accel(*fit[t - 1], *fit[t], *fit[t + 1], true);
    const Joints24 at = accel(truth[t - 1], truth[t], truth[t + 1], true);
    m->accel.push_back(1e3 * (af - at).rowwise().norm().mean());
    m->true_accel.push_back(1e3 * at.rowwise().norm().mean());
    const Joints24 rf = accel(*fit[t - 1], *fit[t], *fit[t + 1], false);
    const Joints24 rt = accel(truth[t - 1], truth[t], truth[t + 1], false);
    m->root_accel.push_back(1e3 * (rf.row(0) - rt.row(0)).norm());
  }
}

void AddPose(const JointTrack& fit, const std::vector<Joints24>& truth, Metrics* m) {
  for (size_t t = 0; t < truth.size(); ++t) {
    if (!fit[t]) continue;
    m->pa12.push_back(1e3 * PaMpjpeOver(*fit[t], truth[t], LimbJointIds()));
    m->pa24.push_back(1e3 * PaMpjpe(*fit[t], truth[t]));
  }
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

int Run(const Args& a) {
  AssetSearch search;
  search.source_tree = BODYFIT_ASSETS_DIR;
  const AssetPaths assets = ResolveAssetPaths(search);
  const BodyModel model = LoadBodyModel(assets.body_model);
  const Body25ModelPoints points = MakeBody25ModelPoints(model);
  FitOptions single;
  single.pose_prior = LoadNamedPosePrior(a.prior, assets, {}).prior;
  single.prior_starts = a.starts;
  single.hypotheses.enabled = a.hypotheses;
  if (a.lifter != "none")
    single.lifter = std::make_shared<const KeypointLifter>(KeypointLifter::Load(a.lifter == "auto" ? assets.lifter : a.lifter));
  a.sequence.Validate();
  SequenceOptions so = a.sequence;
  so.fps = a.fps;

  BODYFIT_CHECK(FileExists(a.clips_file)) << a.clips_file
                                          << ": not found (cmake --build build --target pose_sets writes it)";
  const PoseSet set = LoadPoseSet(a.clips_file);
  std::vector<std::vector<int>> records(set.clips.size());
  for (size_t i = 0; i < set.poses.size(); ++i) records[set.poses[i].clip].push_back(static_cast<int>(i));
  for (std::vector<int>& r : records)
    std::stable_sort(r.begin(), r.end(), [&](int x, int y) { return set.poses[x].frame < set.poses[y].frame; });
  const std::vector<int> clips = PickClips(set, a, records);
  BODYFIT_CHECK(!clips.empty()) << a.clips_file << ": no " << a.set << " clip has " << a.frames << " frames at "
                                << a.fps << " fps";
  std::printf("sequence_bench: %zu %s clips x %d frames at %.0f fps, prior %s, %d more starts, hypotheses %s, "
              "lifter %s, detector keypoints, %.0f %% frames missing, limb points missing for 3-10 frames at %.1f %% per frame\n",
              clips.size(), a.set.c_str(), a.frames, a.fps, a.prior.c_str(), a.starts, a.hypotheses ? "on" : "off",
              a.lifter.c_str(), 100 * a.frame_drop, 100 * a.point_drop);

  Metrics per_frame, sequence;
  nlohmann::json clips_json = nlohmann::json::array();
  std::mt19937_64 rng(a.seed * 7919 + 1);
  for (int clip : clips) {
    const Video v = MakeVideo(model, points, set, clip, records[clip], a, &rng);
    std::vector<Joints24> truth;
    for (const BodyParams& t : v.truth) truth.push_back(PoseBody(model, t, false).joints);
    const size_t n = v.truth.size();
    JointTrack base(n), seq(n);
    Metrics clip_base, clip_seq;
    if (a.baseline) {
      const double t0 = ThreadCpuSeconds();
      for (size_t k = 0; k < n; ++k) {
        if (!v.present[k]) continue;
        FitInput in;
        in.keypoints = v.keypoints[k];
        in.camera = v.camera;
        const FitResult r = FitBody(model, in, single);
        ++clip_base.frames;
        if (r.ok)
          base[k] = r.joints_in_cam;
        else
          ++clip_base.failed;
      }
      clip_base.cpu_s = ThreadCpuSeconds() - t0;
    }
    std::vector<TrackFrame> frames;
    for (size_t k = 0; k < n; ++k)
      if (v.present[k]) frames.push_back({static_cast<int>(k), v.keypoints[k]});
    const double t0 = ThreadCpuSeconds();
    const TrackFit tf = FitTrack(model, v.camera, frames, single, so);
    clip_seq.cpu_s = ThreadCpuSeconds() - t0;
    clip_seq.frames = static_cast<int>(frames.size());
    clip_seq.cold_fits = tf.cold_fits;
    clip_seq.retries = tf.retries;
    for (const SequenceFrameFit& f : tf.frames) {
      if (f.ok)
        seq[f.frame] = f.result.joints_in_cam;
      else
        ++clip_seq.failed;
    }
    const JointTrack& base_or_seq = a.baseline ? base : seq;
    AddPose(seq, truth, &clip_seq);
    AddAccel(seq, base_or_seq, truth, &clip_seq);
    if (a.baseline) {
      AddPose(base, truth, &clip_base);
      AddAccel(base, seq, truth, &clip_base);
    }
    auto merge = [](const Metrics& from, Metrics* to) {
      for (auto [src, dst] : {std::pair{&from.pa12, &to->pa12}, {&from.pa24, &to->pa24}, {&from.accel, &to->accel},
                              {&from.root_accel, &to->root_accel}, {&from.true_accel, &to->true_accel}})
        dst->insert(dst->end(), src->begin(), src->end());
      to->cpu_s += from.cpu_s;
      to->frames += from.frames;
      to->cold_fits += from.cold_fits;
      to->retries += from.retries;
      to->failed += from.failed;
    };
    merge(clip_base, &per_frame);
    merge(clip_seq, &sequence);
    std::printf("  %s: per-frame PA-MPJPE-12 %.1f accel %.1f cpu %.1f ms/frame | sequence %.1f accel %.1f cpu "
                "%.1f ms/frame, %d cold fits, %d retries\n",
                v.name.c_str(), Mean(clip_base.pa12), Mean(clip_base.accel),
                clip_base.frames ? 1e3 * clip_base.cpu_s / clip_base.frames : 0.0, Mean(clip_seq.pa12),
                Mean(clip_seq.accel), 1e3 * clip_seq.cpu_s / std::max(1, clip_seq.frames), clip_seq.cold_fits,
                clip_seq.retries);
    std::fflush(stdout);
    clips_json.push_back({{"clip", v.name},
                          {"per_frame", {{"pa_mpjpe_12_mm", Mean(clip_base.pa12)}, {"accel_mm", Mean(clip_base.accel)},
                                         {"cpu_s", clip_base.cpu_s}}},
                          {"sequence", {{"pa_mpjpe_12_mm", Mean(clip_seq.pa12)}, {"accel_mm", Mean(clip_seq.accel)},
                                        {"cpu_s", clip_seq.cpu_s}, {"cold_fits", clip_seq.cold_fits}}}});
  }
  std::printf("\n| fit | PA-MPJPE-12 mm | PA-MPJPE-24 mm | accel error mm/frame^2 | pelvis accel error | CPU ms/frame | "
              "failed frames |\n|---|---|---|---|---|---|---|\n");
  auto row = [&](const char* name, const Metrics& m) {
    std::printf("| %s | %.1f | %.1f | %.2f | %.2f | %.1f | %d of %d |\n", name, Mean(m.pa12), Mean(m.pa24),
                Mean(m.accel), Mean(m.root_accel), m.frames ? 1e3 * m.cpu_s / m.frames : 0.0, m.failed, m.frames);
  };
  if (a.baseline) row("per frame", per_frame);
  row("sequence", sequence);
  std::printf("\n(true motion: mean |accel| %.2f mm/frame^2; sequence: %d cold fits, %d warm starts retried)\n",
              Mean(sequence.true_accel), sequence.cold_fits, sequence.retries);
  if (a.baseline && Mean(per_frame.accel) > 0)
    std::printf("accel error %.0f %% lower, PA-MPJPE-12 %+.1f mm, CPU per frame %.2fx the per-frame fit's\n",
                100.0 * (1.0 - Mean(sequence.accel) / Mean(per_frame.accel)), Mean(sequence.pa12) - Mean(per_frame.pa12),
                (sequence.cpu_s / std::max(1, sequence.frames)) / (per_frame.cpu_s / std::max(1, per_frame.frames)));
  if (!a.json_out.empty()) std::ofstream(a.json_out) << nlohmann::json({{"clips", clips_json}}).dump(2) << "\n";
  return 0;
}

}  // namespace
}  // namespace bodyfit

int main(int argc, char** argv) {
  bodyfit::Args a;
  CLI::App app("Sequence fit vs per-frame fit on synthetic keypoint videos of held-out mocap clips");
  app.add_option("--clips", a.clips_file, "Clip set (pose_clips_test.bps)")->capture_default_str();
  app.add_option("--set", a.set, "tune or report takes")->check(CLI::IsMember({"tune", "report"}))->capture_default_str();
  app.add_option("--num-clips", a.num_clips, "Clips (one per take)")->capture_default_str();
  app.add_option("--frames", a.frames, "Frames per clip")->capture_default_str();
  app.add_option("--fps", a.fps, "Video rate (clips are resampled to it)")->capture_default_str();
  app.add_option("--seed", a.seed)->capture_default_str();
  app.add_option("--prior", a.prior)->capture_default_str();
  app.add_option("--point-drop", a.point_drop)->capture_default_str();
  app.add_option("--frame-drop", a.frame_drop)->capture_default_str();
  app.add_option("--baseline", a.baseline, "Also fit every frame alone (1/0)")->capture_default_str();
  app.add_option("--json", a.json_out);
  app.add_option("--starts", a.starts, "Extra starts of the single-image fits (per frame and the cold fits)")
      ->capture_default_str();
  app.add_option("--hypotheses", a.hypotheses, "Limb-depth hypotheses in the single-image fits (1/0)")
      ->capture_default_str();
  app.add_option("--lifter", a.lifter,
                 "Keypoint lifter of the single-image fits (per frame and the cold fits): none, auto (the shipped one, "
                 "as bodyfit fit uses) or a .blf")
      ->capture_default_str();
  app.add_option("--shape-frames", a.sequence.shape_frames)->capture_default_str();
  app.add_option("--pose-weight", a.sequence.pose_weight)->capture_default_str();
  app.add_option("--unseen-pose-weight", a.sequence.unseen_pose_weight)->capture_default_str();
  app.add_option("--orient-weight", a.sequence.orient_weight)->capture_default_str();
  app.add_option("--transl-weight", a.sequence.transl_weight)->capture_default_str();
  app.add_option("--velocity", a.sequence.velocity_prediction)->capture_default_str();
  app.add_option("--smooth-passes", a.sequence.smooth_passes)->capture_default_str();
  app.add_option("--smooth-iterations", a.sequence.smooth_iterations)->capture_default_str();
  app.add_option("--smooth-scale", a.sequence.smooth_weight_scale)->capture_default_str();
  app.add_option("--retry-ratio", a.sequence.retry_ratio)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return bodyfit::Run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sequence_bench: error: %s\n", e.what());
    return 1;
  }
}
