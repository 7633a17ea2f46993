// SPDX-License-Identifier: MIT
#include "hard_suite.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "bench_stats.h"
#include "hard_cases.h"
#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/fit/bench_metrics.h"
#include "bodyfit/fit/fitter.h"
#include "bodyfit/fit/lifter.h"
#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/lbs.h"
#include "bodyfit/model/skeleton.h"
#include "bodyfit/motion/pose_set.h"
#include "bodyfit/prior/pose_ndf_input.h"

namespace bodyfit {
namespace {
struct FitRecord {
  bool ok = false;
  std::string message;
  double pa12 = 0, pa24 = 0, mpjpe = 0, lean_deg = 0;
  double oracle_pa12 = 0;  // the lowest PA-MPJPE-12 of all the fit's attempts
  LimbLengthRatios ratios;
  std::array<int, kNumLimbBones> flips{};
  double fit_to_clean_px = 0, input_to_clean_px = 0;
  int given = 0, outliers = 0;
  double cpu_ms = 0;
  double error_to_input_px = 0;  // FitResult::mean_error_px (what bodyfit fit prints)
  std::string flip_decision;
};

nlohmann::json CameraJson(const HardCase& c) {
  const PinholeCamera& k = c.view.camera;
  return {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"width", k.width}, {"height", k.height},
          {"yaw_deg", c.view.yaw_deg}, {"elevation_deg", c.view.elevation_deg},
          {"distance_m", c.view.distance_m}, {"hfov_deg", c.view.hfov_deg}};
}

std::string CaseStem(const HardCase& c) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "case%04d", c.id);
  return buf;
}

void WriteCaseFiles(const std::string& dir, const HardCase& c, const HardCondition& cond,
                    const Eigen::Matrix<double, 25, 3>& kp, std::string* list) {
  nlohmann::json values = nlohmann::json::array();
  for (int i = 0; i < 25; ++i)
    for (int j = 0; j < 3; ++j) values.push_back(kp(i, j));
  const std::string stem = CaseStem(c), kp_name = stem + "_" + cond.slug + "_keypoints.json";
  const std::string in_name = stem + "_intrinsics.json";
  WriteFileAtomically(dir + "/" + kp_name,
                      nlohmann::json({{"version", 1.3}, {"people", {{{"pose_keypoints_2d", values}}}}}).dump() + "\n");
  const PinholeCamera& k = c.view.camera;
  WriteFileAtomically(dir + "/" + in_name, nlohmann::json({{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
                                                           {"width", k.width}, {"height", k.height}})
                                                   .dump(2) +
                                               "\n");
  // The true body (smplx names, camera frame), readable by bodyfit fit --init.
  WriteFileAtomically(dir + "/" + stem + "_truth.json",
                      nlohmann::json({{"global_orient", c.view.params.global_orient},
                                      {"body_pose", c.view.params.body_pose},
                                      {"betas", c.view.params.betas},
                                      {"transl", c.view.params.transl}})
                              .dump() +
                          "\n");
  *list += "build/app/bodyfit fit --keypoints " + dir + "/" + kp_name + " --intrinsics " + dir + "/" + in_name +
           " --image-size " + std::to_string(k.width) + "x" + std::to_string(k.height) + " --out " + dir + "/out/" +
           stem + "_" + cond.slug + "\n";
}

}  // namespace

const std::vector<std::string>& HardConditionSlugs() {
  static const std::vector<std::string> slugs = [] {
    std::vector<std::string> s;
    for (const HardCondition& c : AllConditions()) s.push_back(c.slug);
    return s;
  }();
  return slugs;
}

int RunHardSuite(const HardSuiteOptions& suite, const BodyModel& model, const FitOptions& options) {
  std::vector<HardCondition> conds;
  for (const HardCondition& c : AllConditions())
    if (suite.conditions.empty() || std::count(suite.conditions.begin(), suite.conditions.end(), c.slug))
      conds.push_back(c);
  for (const std::string& s : suite.conditions)
    BODYFIT_CHECK(std::count(HardConditionSlugs().begin(), HardConditionSlugs().end(), s))
        << "--hard-conditions: unknown condition '" << s << "'";

  PoseSplitStats stats;
  const std::vector<TestPose> poses = LoadTestPoses(model, suite.poses_file, suite.report_set, &stats);
  int camera_failures = 0;
  const std::vector<HardCase> cases = MakeCases(model, poses, suite.cases, suite.seed, &camera_failures);
  const Body25ModelPoints points = MakeBody25ModelPoints(model);

  // The mix.
  int per_category[kNumCategories] = {}, composed[kNumCategories] = {}, depth = 0, behind = 0;
  std::vector<double> elevations, distances, fovs;
  for (const HardCase& c : cases) {
    per_category[static_cast<int>(c.pose.category)]++;
    composed[static_cast<int>(c.pose.category)] += c.pose.composed;
    depth += c.depth_limb;
    behind += std::abs(c.view.yaw_deg) > 90;
    elevations.push_back(c.view.elevation_deg);
    distances.push_back(c.view.distance_m);
    fovs.push_back(c.view.hfov_deg);
  }
  int pool_category[kNumCategories] = {};
  for (const TestPose& p : poses) pool_category[static_cast<int>(p.category)]++;
  std::printf("hard suite: %s set of %s test split (tune: %d poses, %d clips, %d takes; report: %d poses, %d clips, "
              "%d takes), prior %s, seed %u, model %s\n",
              suite.report_set.c_str(), suite.poses_file.c_str(), stats.tune_poses, stats.tune_clips, stats.tune_takes,
              stats.report_poses, stats.report_clips, stats.report_takes, suite.prior_name.c_str(), suite.seed,
              model.id.c_str());
  std::printf("cases %zu (camera draws that failed: %d): ", cases.size(), camera_failures);
  for (int c = 0; c < kNumCategories; ++c)
    std::printf("%s %d (%d composed; mocap pool %d)%s", CategoryName(static_cast<Category>(c)), per_category[c],
                composed[c], pool_category[c], c + 1 < kNumCategories ? ", " : "; ");
  std::printf("depth-pointing limb %.0f%%, seen from behind %.0f%%, elevation median %.0f deg, distance median "
              "%.1f m, hfov median %.0f deg, image %dx%d\n\n",
              100.0 * depth / std::max<size_t>(1, cases.size()), 100.0 * behind / std::max<size_t>(1, cases.size()),
              Percentile(elevations, 0.5), Percentile(distances, 0.5), Percentile(fovs, 0.5),
              LookAtCameraOptions().width, LookAtCameraOptions().height);

  if (!suite.cases_dir.empty()) std::filesystem::create_directories(suite.cases_dir);
  std::string case_list;
  nlohmann::json table = nlohmann::json::array(), bones_json = nlohmann::json::array(), fits = nlohmann::json::array();
  std::vector<std::array<int, 2 * kNumLimbBones>> bone_counts;  // per condition: flipped, counted per bone
  // Per condition and category: PA-MPJPE-12 values, flipped and counted bones.
  struct CategoryStats {
    std::vector<double> pa12;
    int flipped = 0, counted = 0;
  };
  std::vector<std::array<CategoryStats, kNumCategories>> by_category(conds.size());

  std::printf("| condition | fits | fails | PA-MPJPE-12 mm mean / median | PA-MPJPE-24 mm mean / median | MPJPE mm | "
              "depth flips %% | torso lean deg | leg / arm length ratio | 2D fit to clean px | 2D input to clean px | "
              "CPU ms median / p90 | LM iterations median |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (size_t ci = 0; ci < conds.size(); ++ci) {
    const HardCondition& cond = conds[ci];
    const int cond_index = static_cast<int>(
        std::find(HardConditionSlugs().begin(), HardConditionSlugs().end(), cond.slug) - HardConditionSlugs().begin());
    std::vector<double> pa12, pa24, mp, lean, leg, arm, fit2d, in2d, cpu, iterations;
    std::array<int, 2 * kNumLimbBones> bc{};
    int fails = 0;
    std::vector<double> lifter_pa12;
    int lifter_flips[2] = {0, 0};
    for (const HardCase& c : cases) {
      std::mt19937_64 rng = CaseRng(suite.seed, c.id, cond_index);
      const DetectorKeypoints det = DetectorLikeKeypoints(model, points, c.view.params, c.view.camera, cond.detector, &rng);
      FitInput input;
      input.camera = c.view.camera;
      input.keypoints = det.keypoints;
      const Joints24 gt = PoseBody(model, c.view.params, false).joints;
      if (options.lifter) {  // the lifter's estimate alone (mean shape), for comparison
        BodyParams lifted;
        if (options.lifter->Predict(det.keypoints, c.view.camera, options.min_confidence, &lifted)) {
          const Joints24 lj = PoseBody(model, lifted, false).joints;
          lifter_pa12.push_back(1e3 * PaMpjpeOver(lj, gt, LimbJointIds()));
          for (int f : LimbDepthFlips(lj, gt))
            if (f >= 0) lifter_flips[0] += f, lifter_flips[1] += 1;
        }
      }
      const double t0 = ThreadCpuSeconds();
      const FitResult r = FitBody(model, input, options);
      FitRecord rec;
      rec.cpu_ms = 1e3 * (ThreadCpuSeconds() - t0);
      rec.ok = r.ok;
      rec.message = r.message;
      rec.flip_decision = r.flip_decision;
      rec.error_to_input_px = r.mean_error_px;
      for (int i = 0; i < 25; ++i) rec.outliers += det.outlier[i] && det.keypoints(i, 2) > 0;
      if (!suite.cases_dir.empty()) WriteCaseFiles(suite.cases_dir, c, cond, det.keypoints, &case_list);
      if (r.ok) {
        const Joints24 fit = r.joints_in_cam;
        rec.pa12 = 1e3 * PaMpjpeOver(fit, gt, LimbJointIds());
        rec.pa24 = 1e3 * PaMpjpe(fit, gt);
        // Diagnosis: the best attempt by the truth (what a perfect ranking would pick).
        rec.oracle_pa12 = rec.pa12;
        for (const FitAttempt& a : r.attempts)
          if (!a.failed)
            rec.oracle_pa12 = std::min(rec.oracle_pa12, 1e3 * PaMpjpeOver(PoseBody(model, a.params, false).joints, gt,
                                                                           LimbJointIds()));
        rec.mpjpe = 1e3 * Mpjpe(fit, gt);
        rec.lean_deg = TorsoLeanErrorDeg(fit, gt);
        rec.ratios = LimbLengthRatio(fit, gt);
        rec.flips = LimbDepthFlips(fit, gt);
        // 2D: the fitted body's clean points (made as the true ones) and the input, each against
        // the true clean points, over the points given (confidence > 0), outliers included.
        std::mt19937_64 unused(0);
        const DetectorKeypoints fitted =
            DetectorLikeKeypoints(model, points, r.params, c.view.camera, ExactDetector(), &unused);
        double sf = 0, si = 0;
        for (int i = 0; i < 25; ++i) {
          if (!(det.keypoints(i, 2) > 0)) continue;
          sf += (fitted.clean_px.row(i) - det.clean_px.row(i)).norm();
          si += (det.keypoints.row(i).head<2>() - det.clean_px.row(i)).norm();
          ++rec.given;
        }
        rec.fit_to_clean_px = rec.given ? sf / rec.given : 0;
        rec.input_to_clean_px = rec.given ? si / rec.given : 0;
        pa12.push_back(rec.pa12);
        pa24.push_back(rec.pa24);
        mp.push_back(rec.mpjpe);
        lean.push_back(rec.lean_deg);
        leg.push_back(rec.ratios.leg);
        arm.push_back(rec.ratios.arm);
        fit2d.push_back(rec.fit_to_clean_px);
        in2d.push_back(rec.input_to_clean_px);
        CategoryStats& cs = by_category[ci][static_cast<int>(c.pose.category)];
        cs.pa12.push_back(rec.pa12);
        for (int b = 0; b < kNumLimbBones; ++b)
          if (rec.flips[b] >= 0) {
            bc[2 * b] += rec.flips[b];
            bc[2 * b + 1] += 1;
            cs.flipped += rec.flips[b];
            cs.counted += 1;
          }
      } else {
        ++fails;
      }
      cpu.push_back(rec.cpu_ms);
      iterations.push_back(r.iterations);
      if (suite.verbose)
        std::printf("  %s %-26s %-18s %-11s yaw %4.0f el %3.0f d %.1f  PA12 %5.0f mm  flips %d  lean %4.1f  %s\n",
                    CaseStem(c).c_str(), c.pose.name.substr(std::max<size_t>(26, c.pose.name.size()) - 26).c_str(),
                    cond.slug.c_str(),
                    CategoryName(c.pose.category), c.view.yaw_deg, c.view.elevation_deg, c.view.distance_m,
                    rec.pa12, static_cast<int>(std::count(rec.flips.begin(), rec.flips.end(), 1)), rec.lean_deg,
                    r.ok ? r.flip_decision.c_str() : r.message.c_str());
      nlohmann::json flips = nlohmann::json::object();
      for (int b = 0; b < kNumLimbBones; ++b) flips[LimbBones()[b].name] = rec.flips[b];
      fits.push_back({{"case", c.id}, {"pose", c.pose.name}, {"source", c.pose.source}, {"take", c.pose.take},
                      {"category", CategoryName(c.pose.category)}, {"composed", c.pose.composed},
                      {"depth_limb", c.depth_limb},
                      {"condition", cond.slug}, {"camera", CameraJson(c)},
                      {"ok", rec.ok}, {"message", rec.message}, {"flip_decision", rec.flip_decision},
                      {"pa_mpjpe_12_mm", rec.pa12}, {"oracle_pa_mpjpe_12_mm", rec.oracle_pa12}, {"pa_mpjpe_24_mm", rec.pa24}, {"mpjpe_mm", rec.mpjpe},
                      {"depth_flips", flips}, {"torso_lean_deg", rec.lean_deg},
                      {"leg_length_ratio", rec.ratios.leg}, {"arm_length_ratio", rec.ratios.arm},
                      {"fit_to_clean_px", rec.fit_to_clean_px}, {"input_to_clean_px", rec.input_to_clean_px},
                      {"error_to_input_px", rec.error_to_input_px}, {"points_given", rec.given}, {"outliers_given", rec.outliers}, {"cpu_ms", rec.cpu_ms},
                      {"iterations", r.iterations},
                      {"truth", {{"global_orient", c.view.params.global_orient}, {"transl", c.view.params.transl},
                                 {"betas", c.view.params.betas}}}});
    }
    int flipped = 0, counted = 0;
    for (int b = 0; b < kNumLimbBones; ++b) flipped += bc[2 * b], counted += bc[2 * b + 1];
    const double flip_rate = counted ? 100.0 * flipped / counted : 0.0;
    std::printf("| %s | %zu | %d | %.1f / %.1f | %.1f / %.1f | %.1f | %.1f | %.1f | %.3f / %.3f | %.2f | %.2f | "
                "%.0f / %.0f | %.0f |\n",
                cond.name.c_str(), pa12.size(), fails, Mean(pa12), Percentile(pa12, 0.5), Mean(pa24),
                Percentile(pa24, 0.5), Mean(mp), flip_rate, Mean(lean), Mean(leg), Mean(arm), Mean(fit2d), Mean(in2d),
                Percentile(cpu, 0.5), Percentile(cpu, 0.9), Percentile(iterations, 0.5));
    if (!lifter_pa12.empty())
      std::printf("|   (lifter alone, mean shape) | %zu | | %.1f / %.1f | | | %.1f | | | | | | |\n", lifter_pa12.size(),
                  Mean(lifter_pa12), Percentile(lifter_pa12, 0.5),
                  lifter_flips[1] ? 100.0 * lifter_flips[0] / lifter_flips[1] : 0.0);
    std::fflush(stdout);
    bone_counts.push_back(bc);
    table.push_back({{"condition", cond.slug}, {"name", cond.name}, {"fits", pa12.size()}, {"fails", fails},
                     {"pa_mpjpe_12_mm", Mean(pa12)}, {"pa_mpjpe_12_median_mm", Percentile(pa12, 0.5)},
                     {"pa_mpjpe_24_mm", Mean(pa24)}, {"pa_mpjpe_24_median_mm", Percentile(pa24, 0.5)},
                     {"mpjpe_mm", Mean(mp)}, {"depth_flip_rate", flip_rate / 100.0}, {"depth_bones_counted", counted},
                     {"torso_lean_deg", Mean(lean)}, {"leg_length_ratio", Mean(leg)},
                     {"arm_length_ratio", Mean(arm)},
                     {"limb_length_ratio", 0.5 * (Mean(leg) + Mean(arm))}, {"fit_to_clean_px", Mean(fit2d)},
                     {"input_to_clean_px", Mean(in2d)}, {"cpu_ms_median", Percentile(cpu, 0.5)},
                     {"cpu_ms_p90", Percentile(cpu, 0.9)}, {"iterations_median", Percentile(iterations, 0.5)}});
  }

  // Per-bone depth flips.
  std::printf("\nLimb depth flips per bone, %% of the bones whose true depth component exceeds 20 %% of their length "
              "(counted bones in brackets):\n\n| condition |");
  for (const LimbBone& b : LimbBones()) std::printf(" %s |", b.name);
  std::printf("\n|---|");
  for (int b = 0; b < kNumLimbBones; ++b) std::printf("---|");
  std::printf("\n");
  for (size_t ci = 0; ci < conds.size(); ++ci) {
    std::printf("| %s |", conds[ci].name.c_str());
    nlohmann::json row = {{"condition", conds[ci].slug}};
    for (int b = 0; b < kNumLimbBones; ++b) {
      const int f = bone_counts[ci][2 * b], n = bone_counts[ci][2 * b + 1];
      std::printf(" %.1f (%d) |", n ? 100.0 * f / n : 0.0, n);
      row[LimbBones()[b].name] = {{"flip_rate", n ? double(f) / n : 0.0}, {"counted", n}};
    }
    std::printf("\n");
    bones_json.push_back(row);
  }

  // By pose category.
  std::printf("\nBy pose category: PA-MPJPE-12 mm mean / depth flips %% (fits):\n\n| category |");
  for (const HardCondition& c : conds) std::printf(" %s |", c.name.c_str());
  std::printf("\n|---|");
  for (size_t ci = 0; ci < conds.size(); ++ci) std::printf("---|");
  std::printf("\n");
  for (int k = 0; k < kNumCategories; ++k) {
    std::printf("| %s |", CategoryName(static_cast<Category>(k)));
    for (size_t ci = 0; ci < conds.size(); ++ci) {
      const CategoryStats& cs = by_category[ci][k];
      std::printf(" %.1f / %.1f (%zu) |", Mean(cs.pa12), cs.counted ? 100.0 * cs.flipped / cs.counted : 0.0,
                  cs.pa12.size());
    }
    std::printf("\n");
  }

  if (!suite.cases_dir.empty()) {
    WriteFileAtomically(suite.cases_dir + "/commands.txt", case_list);
    std::printf("\nwrote keypoints and intrinsics of %zu fits to %s (commands in %s/commands.txt)\n",
                cases.size() * conds.size(), suite.cases_dir.c_str(), suite.cases_dir.c_str());
  }
  if (!suite.json_out.empty()) {
    const nlohmann::json doc = {{"suite", "hard"}, {"report_set", suite.report_set}, {"seed", suite.seed},
                                {"prior", suite.prior_name}, {"poses_file", suite.poses_file},
                                {"cases", cases.size()}, {"table", table}, {"bones", bones_json}, {"fits", fits}};
    WriteFileAtomically(suite.json_out, doc.dump(1) + "\n");
  }
  return 0;
}

}  // namespace bodyfit
