// SPDX-License-Identifier: MIT
// Synthetic fitting benchmark: known poses (the SMPLify and SPIN fits of the LSP samples when
// ../shared/data is present, plus the hand-made presets), random shapes and cameras, projected to
// BODY_25 keypoints with pixel noise and dropped points, then fitted. Reports PA-MPJPE and MPJPE
// (mm), 2D error (px) and the fit time (median, p90) per condition.
//
//   fit_bench [--model FILE] [--shared DIR] [--shapes N] [--seed S] [--prior l2|none|gmm|posendf|posendf-open]
//             [--prior-file F] [--prior-scale S] [--conditions quick|full]
//             [--poses-file build/pose_sets/pose_set_open.bps --split test --max-poses N]
// With --poses-file the poses are held-out mocap poses of a pose set (joints 1..21, hands at rest),
// each with its own body tilt (the record's global orientation without its heading, so lying and
// bending poses stay so) under the benchmark's random camera yaw; otherwise presets + LSP fits.
// Diagnosis priors (tools only, assets/prior/MODEL_CARD.md "A perfect Pose-NDF"): --prior exact
// (the exact distance to 60,000 training poses, what a perfect Pose-NDF outputs; --exact-vector,
// --exact-distance) and gmm+exact (with --gmm-scale 0: the exact field alone, started from the
// GMM's means).
//
//   fit_bench --suite hard [--report-set report|tune] [--cases N] [--hard-conditions detector,clean,...]
//             [--write-cases DIR] [--json FILE] (+ the prior and start flags above)
// The hard benchmark (hard_suite.h; README "Hard benchmark"): held-out poses, cameras from every
// side and from above, detector-like keypoints, limb depth flips and more metrics.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "bench_poses.h"
#include "bench_stats.h"
#include "bodyfit/core/asset_paths.h"
#include "bodyfit/core/error.h"
#include "bodyfit/fit/fitter.h"
#include "bodyfit/fit/lifter.h"
#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/lbs.h"
#include "bodyfit/model/pose_presets.h"
#include "bodyfit/motion/pose_set.h"
#include "bodyfit/prior/gmm_prior.h"
#include "bodyfit/prior/named_prior.h"
#include "bodyfit/prior/pose_ndf_input.h"
#include "bodyfit/prior/pose_ndf_prior.h"
#include "train_posendf/exact_distance_prior.h"
#include "hard_suite.h"
#include "refine_suite.h"
#include "train_posendf/posendf_train.h"

namespace bodyfit {
namespace {

struct NamedPose {
  std::string name;
  std::array<double, kBodyPoseSize> body_pose;
  Eigen::Matrix3d tilt = Eigen::Matrix3d::Identity();  // body orientation in the +y-up world, no heading
};

// n random poses of one split of a pose set (seeded), as NamedPose.
std::vector<NamedPose> LoadSetPoses(const std::string& path, const std::string& split_name, int max_poses,
                                    unsigned seed) {
  const PoseSet set = LoadPoseSet(path);
  std::vector<int> idx = SplitIndices(set, split_name);
  std::mt19937_64 rng(seed + 17);
  std::shuffle(idx.begin(), idx.end(), rng);
  if (max_poses > 0 && static_cast<int>(idx.size()) > max_poses) idx.resize(max_poses);
  std::vector<NamedPose> poses;
  for (int i : idx) {
    const PoseRecord& r = set.poses[i];
    NamedPose np;
    np.name = set.clips[r.clip].name + ":" + std::to_string(r.frame);
    np.body_pose.fill(0.0);
    RecordJointRotations(r, np.body_pose.data());
    np.tilt = RecordTilt(r);
    poses.push_back(np);
  }
  return poses;
}

std::vector<NamedPose> LoadPoses(const std::string& shared_dir) {
  std::vector<NamedPose> poses;
  for (const std::string& preset : PresetPoseNames()) {
    BodyParams p;
    PresetPose(preset, &p);
    poses.push_back({preset, p.body_pose});
  }
  std::ifstream in(shared_dir + "/samples/lsp/fits.json");
  if (!in) {
    std::fprintf(stderr, "fit_bench: %s/samples/lsp/fits.json not found: presets only\n", shared_dir.c_str());
    return poses;
  }
  const nlohmann::json fits = nlohmann::json::parse(in);
  for (const auto& f : fits) {
    for (const char* key : {"smplify_fit", "spin_static_fit"}) {
      if (!f.contains(key)) continue;
      const std::vector<double> pose = f[key]["pose"].get<std::vector<double>>();
      NamedPose np;
      np.name = f["image"].get<std::string>() + ":" + key;
      std::copy(pose.begin() + 3, pose.end(), np.body_pose.begin());
      poses.push_back(np);
    }
  }
  return poses;
}

// A random 60,000 of the train split's poses (seed 3), canonical quaternions of joints 1..21: the
// "training manifold" of the diagnosis and of --prior exact.
std::vector<float> LoadTrainManifold(const std::string& path) {
  const PoseSet set = LoadPoseSet(path);
  std::vector<int> idx;
  for (size_t i = 0; i < set.poses.size(); ++i)
    if (set.poses[i].split == Split::kTrain) idx.push_back(static_cast<int>(i));
  std::mt19937_64 rng(3);
  std::shuffle(idx.begin(), idx.end(), rng);
  idx.resize(std::min<size_t>(idx.size(), 60000));
  std::vector<float> manifold;
  for (int i : idx) {
    float q[train::kPoseValues];
    for (int j = 0; j < train::kJoints; ++j)
      for (int c = 0; c < 4; ++c) q[4 * j + c] = set.poses[i].quaternions_wxyz[j + 1][c];
    train::CanonicalizePose(q);
    manifold.insert(manifold.end(), q, q + train::kPoseValues);
  }
  return manifold;
}

// The shipped priors as bodyfit finds them: $BODYFIT_ASSETS, else this source tree's assets/, and
// the per-file variables ($BODYFIT_GMM, ...) on top (core/asset_paths.h).
AssetPaths BenchAssets() {
  AssetSearch search;
  search.source_tree = BODYFIT_ASSETS_DIR;
  return ResolveAssetPaths(search);
}

// --write-batch: `items` synthetic OpenPose files (2 px noise, random shape, yaw and depth) and a
// list.txt for `bodyfit fit --list DIR/list.txt --image-size 1000x1000` (the batch benchmark).
int WriteBatchItems(const BodyModel& model, const Body25ModelPoints& points, const std::vector<NamedPose>& poses,
                    const std::string& batch_dir, int batch_items, unsigned seed) {
  std::filesystem::create_directories(batch_dir);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::ofstream list(batch_dir + "/list.txt");
  for (int k = 0; k < batch_items; ++k) {
    BodyParams truth;
    truth.body_pose = poses[k % poses.size()].body_pose;
    for (double& b : truth.betas) b = 0.7 * normal(rng);
    const double yaw = (unit(rng) - 0.5) * 80.0 * M_PI / 180.0;
    const Eigen::Vector3d w = RotationMatrixToAngleAxis(AngleAxisToMatrix(Eigen::Vector3d(0, yaw, 0)) *
                                                        AngleAxisToMatrix(Eigen::Vector3d(M_PI, 0, 0)));
    truth.global_orient = {w.x(), w.y(), w.z()};
    truth.transl = {0.4 * (unit(rng) - 0.5), 0.3 * (unit(rng) - 0.5), 2.5 + 3.5 * unit(rng)};
    PinholeCamera camera = PinholeCamera::FromImageSize(1000, 1000);
    const Eigen::Matrix<double, 25, 3> kp = SyntheticKeypoints(model, points, truth, camera, {2.0, 0.0, false}, &rng);
    nlohmann::json values = nlohmann::json::array();
    for (int i = 0; i < 25; ++i)
      for (int c = 0; c < 3; ++c) values.push_back(kp(i, c));
    char name[64];
    std::snprintf(name, sizeof(name), "item%05d_keypoints.json", k);
    std::ofstream(batch_dir + "/" + name) << nlohmann::json({{"people", {{{"pose_keypoints_2d", values}}}}}).dump();
    list << "- " << name << "\n";
  }
  std::printf("wrote %d items and %s/list.txt\n", batch_items, batch_dir.c_str());
  return 0;
}

// The default (in-distribution) suite: every condition fits every pose x `shapes` random shapes
// and cameras; prints the table (and, with diag, the shipped priors at the fit and the truth).
struct DefaultSuiteArgs {
  std::string conditions, json_out, poses_file, split, prior;
  int shapes = 2;
  unsigned seed = 1;
  double prior_scale = 0;
  bool verbose = false, diag = false;
  // The train poses for --diag's true distance (null: not measured).
  std::shared_ptr<const std::vector<float>> train_manifold;
};

int RunDefaultSuite(const DefaultSuiteArgs& a, const AssetPaths& assets, const BodyModel& model,
                    const std::vector<NamedPose>& poses, const FitOptions& options) {
  const std::string &conditions = a.conditions, &json_out = a.json_out, &poses_file = a.poses_file;
  const std::string &split = a.split, &prior = a.prior;
  const int shapes = a.shapes;
  const unsigned seed = a.seed;
  const double prior_scale = a.prior_scale;
  const bool verbose = a.verbose, diag = a.diag;
  const Body25ModelPoints points = MakeBody25ModelPoints(model);
  // Diagnostics: the shipped Pose-NDF and GMM evaluated at the fitted and the true body pose.
  std::shared_ptr<const PoseNdfPrior> diag_ndf;
  std::shared_ptr<const GmmPosePrior> diag_gmm;
  if (diag) {
    diag_ndf = LoadPoseNdfPrior(assets.posendf);
    diag_gmm = LoadGmmPosePrior(assets.gmm);
  }
  auto ndf_value = [&](const std::array<double, kBodyPoseSize>& body_pose) {
    const PoseNdf& net = *diag_ndf->network();
    std::vector<double> in(net.input_size());
    NdfInputFromBodyQuaternions(net.architecture(), BodyPoseToQuaternions(body_pose.data()), in.data());
    return net.Evaluate(in.data(), nullptr);
  };
  // The true distance (paper Eq. 2) of a fitted pose to the nearest of 60,000 train poses.
  const std::vector<float> no_poses;
  const std::vector<float>& train_manifold = a.train_manifold ? *a.train_manifold : no_poses;
  auto canonical = [](const std::array<double, kBodyPoseSize>& body_pose, std::vector<float>* out) {
    const BodyQuaternions bq = BodyPoseToQuaternions(body_pose.data());
    float q[train::kPoseValues];
    for (int c = 0; c < train::kPoseValues; ++c) q[c] = static_cast<float>(bq[c]);
    train::CanonicalizePose(q);
    out->insert(out->end(), q, q + train::kPoseValues);
  };
  auto gmm_nll = [&](const std::array<double, kBodyPoseSize>& body_pose) {
    return -diag_gmm->gmm().LogLikelihood(body_pose.data());
  };

  struct Condition {
    std::string name;
    SyntheticOptions synth;
  };
  std::vector<Condition> conds = {{"clean", {0.0, 0.0, false}}, {"noise 2px", {2.0, 0.0, false}},
                                  {"noise 5px", {5.0, 0.0, false}}, {"noise 2px + drop 20%", {2.0, 0.2, false}},
                                  {"noise 2px + occluded limb", {2.0, 0.0, true}}};
  if (conditions == "quick") conds.resize(2);

  std::printf("poses %zu (%s) x shapes %d, prior %s%s, model %s\n\n", poses.size(),
              poses_file.empty() ? "presets + LSP fits" : (poses_file + " " + split).c_str(), shapes, prior.c_str(),
              prior_scale > 0 ? (" scale " + std::to_string(prior_scale)).c_str() : "", model.id.c_str());
  std::printf("| condition | PA-MPJPE mm | MPJPE mm | 2D error px | time median ms | time p90 ms | flips tried |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  nlohmann::json table = nlohmann::json::array();
  for (const Condition& cond : conds) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<double> pa, mp, err2d, times, ndf_fit, ndf_gt, gmm_fit, gmm_gt;
    std::vector<float> fitted_q, truth_q;
    int flips = 0;
    for (const NamedPose& pose : poses) {
      for (int s = 0; s < shapes; ++s) {
        BodyParams truth;
        truth.body_pose = pose.body_pose;
        for (double& b : truth.betas) b = 0.7 * normal(rng);
        const double yaw = (unit(rng) - 0.5) * 80.0 * M_PI / 180.0;
        const Eigen::Matrix3d R = AngleAxisToMatrix(Eigen::Vector3d(0, yaw, 0)) *
                                  AngleAxisToMatrix(Eigen::Vector3d(M_PI + 0.15 * normal(rng), 0, 0)) * pose.tilt;
        const Eigen::Vector3d w = RotationMatrixToAngleAxis(R);
        truth.global_orient = {w.x(), w.y(), w.z()};
        PinholeCamera camera = PinholeCamera::FromImageSize(1000, 1000);
        camera.fx = camera.fy = 800.0 + 800.0 * unit(rng);
        truth.transl = {0.4 * (unit(rng) - 0.5), 0.3 * (unit(rng) - 0.5), 2.5 + 3.5 * unit(rng)};
        FitInput input;
        input.camera = camera;
        input.keypoints = SyntheticKeypoints(model, points, truth, camera, cond.synth, &rng);
        const FitResult r = FitBody(model, input, options);
        if (!r.ok) continue;
        const PosedBody gt = PoseBody(model, truth, false);
        const Eigen::Matrix<double, 24, 3> gt_joints = gt.joints;
        pa.push_back(1e3 * PaMpjpe(r.joints_in_cam, gt_joints));
        mp.push_back(1e3 * Mpjpe(r.joints_in_cam, gt_joints));
        err2d.push_back(r.mean_error_px);
        times.push_back(1e3 * r.seconds);
        flips += std::any_of(r.attempts.begin(), r.attempts.end(),
                             [&](const FitAttempt& a) { return a.orientation != r.attempts[0].orientation; });
        if (diag) {
          ndf_fit.push_back(ndf_value(r.params.body_pose));
          ndf_gt.push_back(ndf_value(truth.body_pose));
          gmm_fit.push_back(gmm_nll(r.params.body_pose));
          gmm_gt.push_back(gmm_nll(truth.body_pose));
          canonical(r.params.body_pose, &fitted_q);
          canonical(truth.body_pose, &truth_q);
        }
        if (verbose)
          std::printf("  %-28s %-10s PA %.0f mm  MPJPE %.0f mm  2D %.2f px  depth %.2f/%.2f m  %s\n", pose.name.c_str(),
                      cond.name.c_str(), pa.back(), mp.back(), r.mean_error_px, r.params.transl[2], truth.transl[2],
                      r.flip_decision.c_str());
      }
    }
    std::printf("| %s | %.1f | %.1f | %.2f | %.1f | %.1f | %d/%zu |\n", cond.name.c_str(), Mean(pa), Mean(mp),
                Mean(err2d), Percentile(times, 0.5), Percentile(times, 0.9), flips, times.size());
    if (diag)
      std::printf("|   diag | NDF f fit %.3f (median %.3f) truth %.3f (median %.3f) | GMM -log p fit %.1f truth %.1f |\n",
                  Mean(ndf_fit), Percentile(ndf_fit, 0.5), Mean(ndf_gt), Percentile(ndf_gt, 0.5), Mean(gmm_fit),
                  Mean(gmm_gt));
    if (diag && !train_manifold.empty()) {
      std::vector<int> nearest;
      const std::vector<float> df = train::NearestManifoldDistances(train_manifold, fitted_q, 8, nullptr, &nearest);
      // Which joints are off: mean angle (deg) between each fitted joint and the nearest train pose's.
      std::printf("|   diag | joint angle to the nearest train pose, deg:");
      for (int j = 0; j < train::kJoints; ++j) {
        double sum = 0;
        for (size_t i = 0; i < nearest.size(); ++i) {
          const float* a = fitted_q.data() + i * train::kPoseValues + 4 * j;
          const float* b = train_manifold.data() + size_t(nearest[i]) * train::kPoseValues + 4 * j;
          const double dot = std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
          sum += 2.0 * std::acos(std::min(1.0, dot)) * 180.0 / M_PI;
        }
        std::printf(" %d:%.0f", j + 1, sum / nearest.size());
      }
      std::printf(" |\n");
      const std::vector<float> dt = train::NearestManifoldDistances(train_manifold, truth_q, 8);
      std::vector<double> a(df.begin(), df.end()), b(dt.begin(), dt.end());
      std::printf("|   diag | true distance to train poses: fit %.3f (median %.3f) truth %.3f (median %.3f) |\n", Mean(a),
                  Percentile(a, 0.5), Mean(b), Percentile(b, 0.5));
    }
    table.push_back({{"condition", cond.name}, {"pa_mpjpe_mm", Mean(pa)}, {"mpjpe_mm", Mean(mp)},
                     {"error_2d_px", Mean(err2d)}, {"error_2d_px_max", Percentile(err2d, 1.0)},
                     {"time_median_ms", Percentile(times, 0.5)}, {"time_p90_ms", Percentile(times, 0.9)},
                     {"fits", times.size()}});
  }
  if (!json_out.empty()) std::ofstream(json_out) << table.dump(2) << "\n";
  return 0;
}

}  // namespace

int RunBench(int argc, char** argv) {
  CLI::App app{"bodyfit synthetic fitting benchmark"};
  std::string model_path = BODYFIT_ASSETS_DIR "/body_model/bodyfit_neutral.bfm";
  std::string shared = BODYFIT_SHARED_DATA_DIR;
  int shapes = 2;
  unsigned seed = 1;
  std::string prior = "l2";
  std::string conditions = "full";
  std::string json_out;
  double pose_scale = 1.0, shape_scale = 1.0, bend_scale = 1.0;
  bool verbose = false;
  std::string batch_dir;
  int batch_items = 1000;
  app.add_option("--model", model_path);
  app.add_option("--shared", shared);
  app.add_option("--shapes", shapes, "Random shapes (and cameras) per pose");
  app.add_option("--seed", seed);
  std::string prior_file;
  std::string poses_file, split = "test";
  int max_poses = 0;
  double prior_scale = 0;
  app.add_option("--prior", prior)->check(CLI::IsMember({"l2", "none", "posendf", "posendf-open", "gmm", "gmm-open", "gmm+posendf", "exact", "gmm+exact"}));
  double mix = 1.0;
  app.add_option("--mix", mix, "gmm+posendf: Pose-NDF weight scale relative to its own default");
  double gmm_scale = 1.0;
  app.add_option("--gmm-scale", gmm_scale,
                 "gmm+posendf: the GMM's weight (0: Pose-NDF alone, started from the GMM's means too)");
  std::vector<double> prior_weights;
  app.add_option("--prior-weights", prior_weights, "Pose-prior weight of each annealed stage (overrides)");
  int prior_starts = -1;
  app.add_option("--prior-starts", prior_starts, "FitOptions::prior_starts (default: the library's)");
  double unseen_ankle = -1.0;
  app.add_option("--unseen-ankle", unseen_ankle, "FitOptions::unseen_ankle_weight (default: the library's)");
  std::string selection_prior;
  double selection_weight = 0.0;
  app.add_option("--selection-prior", selection_prior, "FitOptions::selection_prior (a named prior, e.g. posendf)");
  app.add_option("--selection-weight", selection_weight, "FitOptions::selection_prior_weight");
  bool dense_qr = false;
  app.add_flag("--dense-qr", dense_qr, "FitOptions::dense_qr (the solver before 2026-12, for before/after timing)");
  bool jet_jacobian = false;
  app.add_flag("--jet-jacobian", jet_jacobian,
               "FitOptions::analytic_jacobian off: the model points' derivatives by a Jet pass (before 2026-12)");
  std::string lifter_file, lifter_use = "init";
  app.add_option("--lifter", lifter_file, "FitOptions::lifter: keypoint lifter weights (.blf; auto: the shipped one, as bodyfit fit uses; default none)");
  app.add_option("--lifter-use", lifter_use, "FitOptions::lifter_use: init (its estimate refined, the default) or start (one more start)")
      ->check(CLI::IsMember({"start", "init"}));
  double lifter_weights[3] = {-1.0, -1.0, -1.0};
  app.add_option("--lifter-weight", lifter_weights[0], "FitOptions::lifter_init_weight (--lifter-use init)");
  app.add_option("--lifter-unseen-weight", lifter_weights[1], "FitOptions::lifter_unseen_weight");
  app.add_option("--lifter-sigma", lifter_weights[2], "FitOptions::lifter_sigma");
  bool lifter_no_mirror = false;
  double lifter_shape = -1.0;
  app.add_option("--lifter-shape-weight", lifter_shape, "FitOptions::lifter_shape_weight");
  app.add_flag("--lifter-no-mirror", lifter_no_mirror, "KeypointLifter::mirror_average off: the network's direct answer only");
  double lifter_accurate = -1.0, lifter_accurate_scale = -1.0, lifter_accurate_fraction = -1.0;
  app.add_option("--lifter-accurate-fraction", lifter_accurate_fraction, "FitOptions::lifter_accurate_fraction");
  app.add_option("--lifter-accurate", lifter_accurate, "FitOptions::lifter_accurate_ratio (0: off)");
  app.add_option("--lifter-accurate-scale", lifter_accurate_scale, "FitOptions::lifter_accurate_prior_scale");
  double lifter_fallback = -1.0;
  app.add_option("--lifter-fallback", lifter_fallback, "FitOptions::lifter_fallback_fraction (--lifter-use init)");
  double selection_noise = -1.0;
  app.add_option("--selection-noise", selection_noise, "FitOptions::selection_noise_px (default: the library's)");
  double selection_scale = -1.0;
  app.add_option("--selection-prior-scale", selection_scale, "FitOptions::selection_prior_scale (default: the library's)");
  DepthHypothesisOptions hyp;
  int hyp_enabled = -1;
  app.add_option("--hypotheses", hyp_enabled, "Limb-depth hypotheses on (1) or off (0) (default: the library's)");
  app.add_option("--hyp-after", hyp.after_stages, "DepthHypothesisOptions::after_stages");
  app.add_option("--hyp-screen", hyp.screen, "DepthHypothesisOptions::screen");
  app.add_option("--hyp-iterations", hyp.screen_iterations, "DepthHypothesisOptions::screen_iterations");
  app.add_option("--hyp-refine", hyp.refine, "DepthHypothesisOptions::refine");
  app.add_option("--hyp-lean", hyp.torso_lean, "DepthHypothesisOptions::torso_lean (1/0)");
  app.add_option("--hyp-starts", hyp.branch_starts, "DepthHypothesisOptions::branch_starts");
  app.add_option("--same-basin", hyp.same_basin_m, "DepthHypothesisOptions::same_basin_m (0: off)");
  double ftol = 0.0;
  app.add_option("--ftol", ftol, "FitOptions::function_tolerance (default: the library's)");
  app.add_option("--branch-ratio", hyp.branch_energy_ratio, "DepthHypothesisOptions::branch_energy_ratio (0: off)");
  app.add_option("--hyp-snap", hyp.snap_to_keypoints, "DepthHypothesisOptions::snap_to_keypoints (1/0)");
  app.add_option("--prior-file", prior_file, "Weights for --prior posendf/posendf-open/gmm (default: the shipped ones)");
  app.add_option("--prior-scale", prior_scale,
                 "weight_scale of the Pose-NDF or GMM prior (default: PoseNdfPriorOptions / GmmPriorOptions)");
  double ndf_l2 = -1.0;  // < 0: as bodyfit fit (PoseNdfPriorOptions)
  std::string ndf_form = "projection";
  app.add_option("--posendf-form", ndf_form,
                 "Pose-NDF's residual: projection (the shipped setting) or distance (one residual f, the first "
                 "session's; with --prior-scale 16 --posendf-l2 1 --posendf-starts 0 as then)")
      ->check(CLI::IsMember({"projection", "distance"}));
  std::string ndf_precision;  // empty: the library's (PoseNdfPriorOptions::eval)
  app.add_option("--posendf-precision", ndf_precision,
                 "Pose-NDF's arithmetic in the fit: float, half or int8 (PoseNdfPrecision kFloat, kHalfWeights, "
                 "kInt8Weights; default: the library's)")
      ->check(CLI::IsMember({"float", "half", "int8"}));
  std::string ndf_isa;  // empty: the best this CPU has
  app.add_option("--posendf-isa", ndf_isa, "Pose-NDF's kernels in the fit: generic, avx2 or avx512 (default: the best)")
      ->check(CLI::IsMember({"generic", "avx2", "avx512"}));
  bool ndf_starts = true;
  app.add_option("--posendf-starts", ndf_starts, "Pose-NDF: start also from the matching GMM's means (1/0)");
  bool exact_vector = false;
  app.add_flag("--exact-vector", exact_vector, "--prior exact: the distance as 63 residuals (full-rank curvature)");
  std::string exact_distance = "eq2";
  app.add_option("--exact-distance", exact_distance,
                 "--prior exact: eq2 (paper Eq. 2, all joint weights 1), eq2-root (weights larger near the root) or "
                 "official (the release's mean 1 - |q . q'|)")
      ->check(CLI::IsMember({"eq2", "eq2-root", "official"}));
  app.add_option("--posendf-l2", ndf_l2, "PoseNdfPriorOptions::seen_joint_l2_scale (L2 beside Pose-NDF)");
  app.add_option("--poses-file", poses_file, "Draw the poses from this pose set (.bps) instead of presets + LSP");
  app.add_option("--split", split, "Split of --poses-file")->check(CLI::IsMember({"train", "validation", "test"}));
  app.add_option("--max-poses", max_poses, "At most this many poses of --poses-file (random, seeded)");
  app.add_option("--conditions", conditions)->check(CLI::IsMember({"quick", "full"}));
  app.add_option("--json", json_out, "Also write the table as JSON");
  app.add_flag("--verbose", verbose, "One line per fit");
  bool diag = false;
  app.add_flag("--diag", diag, "Also report the shipped priors' values at the fit and at the truth (Pose-NDF f, GMM -log p)");
  app.add_option("--write-batch", batch_dir,
                 "Instead of fitting: write --batch-items synthetic OpenPose files and a list.txt for "
                 "`bodyfit fit --list DIR/list.txt --image-size 1000x1000` (batch benchmark)");
  app.add_option("--batch-items", batch_items);
  app.add_option("--pose-scale", pose_scale, "Multiply the stage pose-prior weights (tuning)");
  app.add_option("--shape-scale", shape_scale, "Multiply the stage shape weights (tuning)");
  app.add_option("--bend-scale", bend_scale, "Multiply the stage bending weights (tuning)");
  std::string suite = "default";
  app.add_option("--suite", suite,
                 "default (the in-distribution benchmark above), hard (README \"Hard benchmark\") or refine "
                 "(README \"Refinement benchmark\")")
      ->check(CLI::IsMember({"default", "hard", "refine"}));
  std::string init_from;
  app.add_option("--init-from", init_from,
                 "Refine from initial estimates: simulated (regressor-like errors around the truth; = --suite refine)")
      ->check(CLI::IsMember({"simulated"}));
  RegressorErrorOptions regressor;
  app.add_option("--init-level", regressor.level, "--suite refine: scale of the simulated estimates' errors (1: realistic)")
      ->check(CLI::Range(0.0, 10.0));
  double init_weight = -1.0, init_unseen_weight = -1.0, sigma = -1.0;
  app.add_option("--sigma", sigma, "FitOptions::sigma, the Geman-McClure scale in scaled px (default: the library's)");
  double last_sigma = -1.0;
  app.add_option("--last-sigma", last_sigma, "The last stage's FitStage::sigma (0: FitOptions::sigma; default: the library's)");
  double init_sigma = -1.0;
  app.add_option("--init-sigma", init_sigma, "FitOptions::init_sigma, the same with an init (default: the library's)");
  app.add_option("--init-weight", init_weight, "FitOptions::init_weight (default: the library's)");
  app.add_option("--init-unseen-weight", init_unseen_weight, "FitOptions::init_unseen_weight (default: the library's)");
  HardSuiteOptions hard;
  app.add_option("--report-set", hard.report_set, "--suite hard: the report set (default) or the tune set")
      ->check(CLI::IsMember({"report", "tune"}));
  app.add_option("--cases", hard.cases, "--suite hard: cases (pose, shape, camera), each fitted in every condition");
  app.add_option("--hard-conditions", hard.conditions,
                 "--suite hard: only these conditions (detector, detector-occluded, studio14, clean)")
      ->delimiter(',');
  app.add_option("--write-cases", hard.cases_dir,
                 "--suite hard: write each fit's keypoints (OpenPose JSON) and intrinsics JSON here, and "
                 "commands.txt to re-run them with bodyfit fit");
  CLI11_PARSE(app, argc, argv);
  if (!init_from.empty()) suite = "refine";
  // The hard and refine suites measure what users get: the library's default prior unless --prior
  // says otherwise.
  if ((suite == "hard" || suite == "refine") && app.count("--prior") == 0) prior = "gmm";

  const BodyModel model = LoadBodyModel(model_path);
  const Body25ModelPoints points = MakeBody25ModelPoints(model);
  const std::vector<NamedPose> poses =
      suite != "default" ? std::vector<NamedPose>()
                      : (poses_file.empty() ? LoadPoses(shared) : LoadSetPoses(poses_file, split, max_poses, seed));
  FitOptions options;
  NamedPriorOptions prior_options;
  prior_options.file = prior_file;
  if (prior_scale > 0) prior_options.posendf.weight_scale = prior_options.gmm.weight_scale = prior_scale;
  if (ndf_l2 >= 0) prior_options.posendf.seen_joint_l2_scale = ndf_l2;
  if (ndf_form == "distance") prior_options.posendf.residual = PoseNdfPriorOptions::Residual::kDistance;
  if (ndf_precision == "float") prior_options.posendf.eval.precision = PoseNdfPrecision::kFloat;
  if (ndf_precision == "half") prior_options.posendf.eval.precision = PoseNdfPrecision::kHalfWeights;
  if (ndf_precision == "int8") prior_options.posendf.eval.precision = PoseNdfPrecision::kInt8Weights;
  if (ndf_isa == "generic") prior_options.posendf.eval.isa = PoseNdfIsa::kGeneric;
  if (ndf_isa == "avx2") prior_options.posendf.eval.isa = PoseNdfIsa::kAvx2;
  if (ndf_isa == "avx512") prior_options.posendf.eval.isa = PoseNdfIsa::kAvx512;
  prior_options.posendf_gmm_starts = ndf_starts;
  // --prior exact: the exact distance to the training poses (the oracle that Pose-NDF learns);
  // the training poses of --poses-file (else of the shipped all set), weight scale as Pose-NDF's.
  ExactDistanceOptions exact_options;
  exact_options.weight_scale = prior_scale > 0 ? prior_scale : PoseNdfPriorOptions::DistanceForm().weight_scale;
  exact_options.seen_joint_l2_scale = ndf_l2 >= 0 ? ndf_l2 : 1.0;
  exact_options.vector_residual = exact_vector;
  if (exact_distance == "official") exact_options.distance = ExactDistanceOptions::Distance::kOfficial;
  if (exact_distance == "eq2-root") exact_options.joint_weights = ExactDistanceOptions::RootHeavyJointWeights();
  // The training poses, read once for --prior exact and --diag.
  std::shared_ptr<const std::vector<float>> manifold;
  auto train_poses = [&]() {
    const std::string path = poses_file.empty() ? std::string("build/pose_sets/pose_set_all.bps") : poses_file;
    if (!manifold) manifold = std::make_shared<const std::vector<float>>(LoadTrainManifold(path));
    return manifold;
  };
  auto exact_prior = [&]() { return std::make_shared<ExactDistancePrior>(train_poses(), exact_options); };
  const AssetPaths assets = BenchAssets();
  if (prior == "gmm+posendf" || prior == "gmm+exact") {
    // The shipped GMM x --gmm-scale, plus Pose-NDF (--prior-file, --prior-scale, --posendf-l2 apply
    // to it) or the exact distance, x --mix.
    std::shared_ptr<const PosePrior> second;
    if (prior == "gmm+exact")
      second = exact_prior();
    else
      second = LoadNamedPosePrior("posendf", assets, prior_options).prior;
    std::vector<SumPosePrior::Member> members = {{LoadNamedPosePrior("gmm", assets).prior, gmm_scale}, {second, mix}};
    options.pose_prior = std::make_shared<SumPosePrior>(members, prior);
  } else if (prior == "exact") {
    options.pose_prior = exact_prior();
  } else {
    options.pose_prior = LoadNamedPosePrior(prior, assets, prior_options).prior;
  }
  if (prior_starts >= 0) options.prior_starts = prior_starts;
  if (unseen_ankle >= 0) options.unseen_ankle_weight = unseen_ankle;
  if (selection_scale >= 0) options.selection_prior_scale = selection_scale;
  if (selection_noise >= 0) options.selection_noise_px = selection_noise;
  options.dense_qr = dense_qr;
  options.analytic_jacobian = !jet_jacobian;
  if (ftol > 0) options.function_tolerance = ftol;
  if (!lifter_file.empty()) {
    KeypointLifter lifter = KeypointLifter::Load(lifter_file == "auto" ? BenchAssets().lifter : lifter_file);
    lifter.mirror_average = !lifter_no_mirror;
    if (lifter_shape >= 0) options.lifter_shape_weight = lifter_shape;
    options.lifter = std::make_shared<const KeypointLifter>(std::move(lifter));
    options.lifter_use = lifter_use == "init" ? LifterUse::kInit : LifterUse::kStart;
    if (lifter_weights[0] >= 0) options.lifter_init_weight = lifter_weights[0];
    if (lifter_weights[1] >= 0) options.lifter_unseen_weight = lifter_weights[1];
    if (lifter_weights[2] > 0) options.lifter_sigma = lifter_weights[2];
    if (lifter_fallback >= 0) options.lifter_fallback_fraction = lifter_fallback;
    if (lifter_accurate >= 0) options.lifter_accurate_ratio = lifter_accurate;
    if (lifter_accurate_fraction >= 0) options.lifter_accurate_fraction = lifter_accurate_fraction;
    if (lifter_accurate_scale > 0) options.lifter_accurate_prior_scale = lifter_accurate_scale;
  }
  if (!selection_prior.empty()) {
    options.selection_prior = LoadNamedPosePrior(selection_prior, assets).prior;
    options.selection_prior_weight = selection_weight;
  }
  {
    const bool enabled = hyp_enabled < 0 ? options.hypotheses.enabled : hyp_enabled != 0;
    options.hypotheses = hyp;
    options.hypotheses.enabled = enabled;
  }
  for (size_t i = 0; i + 1 < options.stages.size() && i < prior_weights.size(); ++i)
    options.stages[i + 1].pose_prior_weight = prior_weights[i];
  for (FitStage& s : options.stages) {
    s.pose_prior_weight *= pose_scale;
    s.shape_weight *= shape_scale;
    s.bending_weight *= bend_scale;
  }

  if (init_weight >= 0) options.init_weight = init_weight;
  if (init_unseen_weight >= 0) options.init_unseen_weight = init_unseen_weight;
  if (sigma > 0) options.sigma = sigma;
  if (last_sigma >= 0) options.stages.back().sigma = last_sigma;
  if (init_sigma > 0) options.init_sigma = init_sigma;
  if (suite == "hard" || suite == "refine") {
    if (!poses_file.empty()) hard.poses_file = poses_file;
    hard.seed = seed;
    hard.json_out = json_out;
    hard.verbose = verbose;
    hard.prior_name = prior + (prior_starts >= 0 ? " (prior starts " + std::to_string(prior_starts) + ")" : "");
    return suite == "hard" ? RunHardSuite(hard, model, options) : RunRefineSuite(hard, regressor, model, options);
  }

  if (!batch_dir.empty()) return WriteBatchItems(model, points, poses, batch_dir, batch_items, seed);
  DefaultSuiteArgs args;
  args.conditions = conditions;
  args.json_out = json_out;
  args.poses_file = poses_file;
  args.split = split;
  args.prior = prior;
  args.shapes = shapes;
  args.seed = seed;
  args.prior_scale = prior_scale;
  args.verbose = verbose;
  args.diag = diag;
  if (diag && !poses_file.empty()) args.train_manifold = train_poses();
  return RunDefaultSuite(args, assets, model, poses, options);
}

}  // namespace bodyfit

int main(int argc, char** argv) {
  try {
    return bodyfit::RunBench(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fit_bench: error: %s\n", e.what());
    return 1;
  }
}
