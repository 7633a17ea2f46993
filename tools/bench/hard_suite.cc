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
#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/fit/bench_metrics.h"
#include "bodyfit/fit/fitter.h"
#include "bodyfit/fit/synthetic.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/lbs.h"
#include "bodyfit/model/skeleton.h"
#include "bodyfit/motion/pose_set.h"
#include "bodyfit/prior/pose_ndf_input.h"

namespace bodyfit {
namespace {

constexpr double kDeg = 180.0 / M_PI;

// ---- Poses: the test split, tune/report, categories ----

// 64-bit FNV-1a: a hash that does not change between compilers or runs.
std::uint64_t Fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The sources whose whole test split goes to the report set (never tuned on): the DeepMimic demo
// clips (acrobatics and martial arts, the most unusual motion of the set).
bool HeldOutSource(const std::string& source) { return source == "deepmimic"; }

// Tune or report: a take (one actor's takes of one motion: the pose set keeps a take in one split)
// is in the tune set when its FNV-1a hash is 0 mod 3, so about a third of the takes; all of a
// held-out source is in the report set. Mirrored poses share their original's take.
bool InTuneSet(const PoseSet& set, const PoseSetClip& clip) {
  if (HeldOutSource(set.sources[clip.source].name)) return false;
  return Fnv1a(clip.take) % 3 == 0;
}

enum class Category { kLying, kKneeling, kSitting, kRaisedKnee, kOther };
constexpr int kNumCategories = 5;
const char* CategoryName(Category c) {
  switch (c) {
    case Category::kLying: return "lying";
    case Category::kKneeling: return "kneeling";
    case Category::kSitting: return "sitting";
    case Category::kRaisedKnee: return "raised knee";
    case Category::kOther: return "other";
  }
  return "?";
}
// Share of the cases drawn from each category (the rest of a category's share goes to "other"
// where a set has no such pose).
constexpr double kCategoryShare[kNumCategories] = {0.15, 0.15, 0.15, 0.15, 0.40};
// Share of the cases whose camera must see a limb bone pointing at or away from it.
constexpr double kDepthLimbShare = 0.6;
constexpr double kDepthLimbFraction = 0.5;  // |dz| > half the bone's length

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)) * kDeg; }

// Categories from the pose on the mean shape in the +y-up world (exclusive, first match wins):
//   lying:       pelvis -> neck 60-120 deg from vertical and all joints within 0.5 m of height;
//   kneeling:    a knee flexed > 60 deg within 0.15 m of the lowest joint, torso < 60 deg from vertical;
//   sitting:     both hips flexed > 60 deg (thigh against the pelvis' down axis), both knees > 60 deg,
//                torso < 45 deg from vertical;
//   raised knee: a hip flexed > 60 deg;
//   other:       the rest.
Category Categorize(const BodyModel& model, const std::array<double, kBodyPoseSize>& body_pose,
                    const Eigen::Matrix3d& tilt) {
  BodyParams p;
  p.body_pose = body_pose;
  const Eigen::Vector3d w = RotationMatrixToAngleAxis(tilt);
  p.global_orient = {w.x(), w.y(), w.z()};
  const PosedBody b = PoseBody(model, p, false);
  auto J = [&](int j) { return Eigen::Vector3d(b.joints.row(j).transpose()); };
  const Eigen::Vector3d up(0, 1, 0), pelvis_down = -(tilt * up);
  const double torso = AngleDeg(J(kNeck) - J(kPelvis), up);
  const double lowest = b.joints.col(1).minCoeff(), extent = b.joints.col(1).maxCoeff() - lowest;
  double knee[2], hip[2], knee_height[2];
  for (int s = 0; s < 2; ++s) {
    const int h = s ? kRightHip : kLeftHip, k = s ? kRightKnee : kLeftKnee, a = s ? kRightAnkle : kLeftAnkle;
    knee[s] = AngleDeg(J(k) - J(h), J(a) - J(k));
    hip[s] = AngleDeg(J(k) - J(h), pelvis_down);
    knee_height[s] = J(k).y() - lowest;
  }
  if (torso > 60 && torso < 120 && extent < 0.5) return Category::kLying;
  for (int s = 0; s < 2; ++s)
    if (knee[s] > 60 && knee_height[s] < 0.15 && torso < 60) return Category::kKneeling;
  if (std::min(hip[0], hip[1]) > 60 && std::min(knee[0], knee[1]) > 60 && torso < 45) return Category::kSitting;
  if (std::max(hip[0], hip[1]) > 60) return Category::kRaisedKnee;
  return Category::kOther;
}

struct TestPose {
  std::string name;  // clip name:frame(:mirrored); composed poses: "composed <category> legs on <name>"
  std::string source, take;
  bool composed = false;
  std::array<double, kBodyPoseSize> body_pose{};
  Eigen::Matrix3d tilt = Eigen::Matrix3d::Identity();  // orientation in the +y-up world, heading removed
  Category category = Category::kOther;
};

struct PoseSplitStats {
  int tune_poses = 0, report_poses = 0;
  int tune_takes = 0, report_takes = 0;
  int tune_clips = 0, report_clips = 0;
};

std::vector<TestPose> LoadTestPoses(const BodyModel& model, const std::string& path, bool tune, PoseSplitStats* stats) {
  const PoseSet set = LoadPoseSet(path);
  std::map<std::string, bool> takes;
  std::vector<bool> clip_seen(set.clips.size(), false);
  std::vector<TestPose> poses;
  for (const PoseRecord& r : set.poses) {
    if (r.split != Split::kTest) continue;
    const PoseSetClip& clip = set.clips[r.clip];
    const bool in_tune = InTuneSet(set, clip);
    (in_tune ? stats->tune_poses : stats->report_poses)++;
    if (!clip_seen[r.clip]) {
      clip_seen[r.clip] = true;
      (in_tune ? stats->tune_clips : stats->report_clips)++;
      if (takes.emplace(set.sources[clip.source].name + "/" + clip.take, in_tune).second)
        (in_tune ? stats->tune_takes : stats->report_takes)++;
    }
    if (in_tune != tune) continue;
    TestPose p;
    p.name = clip.name + ":" + std::to_string(r.frame) + ((r.flags & kPoseFlagMirrored) ? ":mirrored" : "");
    p.source = set.sources[clip.source].name;
    p.take = clip.take;
    for (int j = 1; j <= 21; ++j) {
      const double q[4] = {r.quaternions_wxyz[j][0], r.quaternions_wxyz[j][1], r.quaternions_wxyz[j][2],
                           r.quaternions_wxyz[j][3]};
      QuaternionToAngleAxisShortest(q, &p.body_pose[3 * (j - 1)]);
    }
    const Eigen::Matrix3d R0 = RecordQuaternion(r, 0).toRotationMatrix();
    const Eigen::Vector3d f = R0 * Eigen::Vector3d::UnitZ();
    p.tilt = AngleAxisToMatrix(Eigen::Vector3d(0, -std::atan2(f.x(), f.z()), 0)) * R0;
    p.category = Categorize(model, p.body_pose, p.tilt);
    poses.push_back(std::move(p));
  }
  return poses;
}

// ---- Composed poses: the categories the test split lacks ----

void SetJoint(std::array<double, kBodyPoseSize>* pose, int joint, double x, double y, double z) {
  double* w = &(*pose)[3 * (joint - 1)];
  w[0] = x, w[1] = y, w[2] = z;
}

// A pose of `target` (lying, kneeling, sitting or raised knee) built on a mocap pose `base`: its
// spine, neck, head and arms are kept; the legs (hips, knees, ankles) come from a randomised
// template, and the body is turned upright (sitting, kneeling: pelvis leaning by -0.3..+0.3 rad
// about its x axis). Lying keeps the whole pose and turns it onto its back, front or side.
// Axis-angle about x: hip < 0 swings the thigh forward, knee > 0 flexes (as pose_presets.cc).
// Templates: sitting on a chair: hips -1.2..-1.75, knees 1.2..1.9; kneeling on both knees: hips
// 0..-0.4, knees 1.7..2.4, or on one knee: front hip -1.3..-1.7 and knee 1.3..1.8, back hip
// -0.3..0.2 and knee 1.5..2.0; raised knee: standing hip 0..-0.2 and knee 0..0.3, raised hip
// -1.1..-1.9 and knee 0.6..2.0. Re-drawn (up to 10 times) until Categorize agrees.
TestPose ComposePose(const BodyModel& model, Category target, const TestPose& base, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto U = [&](double a, double b) { return a + (b - a) * unit(*rng); };
  TestPose p = base;
  for (int attempt = 0; attempt < 10; ++attempt) {
    p.body_pose = base.body_pose;
    p.tilt = AngleAxisToMatrix(Eigen::Vector3d(U(-0.3, 0.3), 0, 0));
    const bool left_first = unit(*rng) < 0.5;
    const int h[2] = {left_first ? kLeftHip : kRightHip, left_first ? kRightHip : kLeftHip};
    const int k[2] = {left_first ? kLeftKnee : kRightKnee, left_first ? kRightKnee : kLeftKnee};
    const int a[2] = {left_first ? kLeftAnkle : kRightAnkle, left_first ? kRightAnkle : kLeftAnkle};
    auto out = [&](int hip) { return (hip == kLeftHip ? 1.0 : -1.0) * U(0.0, 0.25); };  // abduction
    for (int s = 0; s < 2; ++s) SetJoint(&p.body_pose, a[s], U(-0.3, 0.3), U(-0.2, 0.2), 0.0);
    switch (target) {
      case Category::kSitting: {
        const double hip = U(1.2, 1.75), knee = U(1.2, 1.9);
        for (int s = 0; s < 2; ++s) {
          SetJoint(&p.body_pose, h[s], -(hip + U(-0.15, 0.15)), 0.0, out(h[s]));
          SetJoint(&p.body_pose, k[s], knee + U(-0.2, 0.2), 0.0, 0.0);
        }
        break;
      }
      case Category::kKneeling:
        if (unit(*rng) < 0.5) {
          for (int s = 0; s < 2; ++s) {
            SetJoint(&p.body_pose, h[s], -U(0.0, 0.4), 0.0, out(h[s]));
            SetJoint(&p.body_pose, k[s], U(1.7, 2.4), 0.0, 0.0);
          }
        } else {
          SetJoint(&p.body_pose, h[0], -U(1.3, 1.7), 0.0, out(h[0]));
          SetJoint(&p.body_pose, k[0], U(1.3, 1.8), 0.0, 0.0);
          SetJoint(&p.body_pose, h[1], U(-0.3, 0.2), 0.0, out(h[1]));
          SetJoint(&p.body_pose, k[1], U(1.5, 2.0), 0.0, 0.0);
        }
        break;
      case Category::kRaisedKnee:
        p.tilt = base.tilt;
        SetJoint(&p.body_pose, h[0], -U(0.0, 0.2), 0.0, out(h[0]));
        SetJoint(&p.body_pose, k[0], U(0.0, 0.3), 0.0, 0.0);
        SetJoint(&p.body_pose, h[1], -U(1.1, 1.9), 0.0, out(h[1]));
        SetJoint(&p.body_pose, k[1], U(0.6, 2.0), 0.0, 0.0);
        break;
      case Category::kLying: {
        // Onto the back (+90 deg about x), the front (-90) or a side (+-90 about z), plus a little.
        const int way = static_cast<int>(unit(*rng) * 4) % 4;
        const double angle = (way % 2 ? -1.0 : 1.0) * M_PI / 2 + U(-0.2, 0.2);
        const Eigen::Vector3d axis = way < 2 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
        p.tilt = AngleAxisToMatrix(angle * axis) * base.tilt;
        break;
      }
      case Category::kOther: return base;
    }
    p.category = Categorize(model, p.body_pose, p.tilt);
    if (p.category == target) break;
  }
  p.composed = true;
  p.name = std::string("composed ") + CategoryName(target) + " on " + base.name;
  return p;
}

// ---- Cases ----

struct HardCase {
  int id = 0;
  TestPose pose;
  bool depth_limb_required = false;
  bool depth_limb = false;  // some limb bone has |dz| > half its length (whether required or not)
  LookAtView view;          // camera + the true body in the camera frame
};

std::vector<HardCase> MakeCases(const BodyModel& model, const std::vector<TestPose>& poses, int n, unsigned seed,
                                int* camera_failures) {
  std::vector<std::vector<int>> pools(kNumCategories);
  for (size_t i = 0; i < poses.size(); ++i) pools[static_cast<int>(poses[i].category)].push_back(static_cast<int>(i));
  std::mt19937_64 rng(seed * 7919ull + 11);
  for (auto& pool : pools) std::shuffle(pool.begin(), pool.end(), rng);
  std::vector<size_t> next(kNumCategories, 0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<HardCase> cases;
  *camera_failures = 0;
  for (int k = 0; static_cast<int>(cases.size()) < n && k < 20 * n; ++k) {
    // Category by share; an exhausted or empty category draws from "other".
    double u = unit(rng);
    int c = 0;
    while (c < kNumCategories - 1 && u >= kCategoryShare[c]) u -= kCategoryShare[c++];
    // A hard category: half of its cases (and all once its mocap poses are used up) composed on
    // an "other" pose.
    const int other = kNumCategories - 1;
    const bool compose = c != other && (unit(rng) < 0.5 || next[c] >= pools[c].size());
    if (next[compose ? other : c] >= pools[compose ? other : c].size()) break;  // no poses left
    HardCase hc;
    hc.id = static_cast<int>(cases.size());
    if (compose)
      hc.pose = ComposePose(model, static_cast<Category>(c), poses[pools[other][next[other]++]], &rng);
    else
      hc.pose = poses[pools[c][next[c]++]];
    hc.depth_limb_required = unit(rng) < kDepthLimbShare;
    BodyParams world;
    world.body_pose = hc.pose.body_pose;
    for (double& b : world.betas) b = 0.7 * normal(rng);
    const Eigen::Vector3d w = RotationMatrixToAngleAxis(hc.pose.tilt);
    world.global_orient = {w.x(), w.y(), w.z()};
    LookAtCameraOptions cam;
    cam.min_limb_depth_fraction = hc.depth_limb_required ? kDepthLimbFraction : 0.0;
    hc.view = SampleLookAtView(model, world, cam, &rng);
    if (!hc.view.ok) {
      ++*camera_failures;  // the pose is skipped (logged in the mix line)
      continue;
    }
    const std::array<double, kNumLimbBones> f = LimbDepthFractions(PoseBody(model, hc.view.params, false).joints);
    hc.depth_limb = *std::max_element(f.begin(), f.end()) > kDepthLimbFraction;
    cases.push_back(hc);
  }
  return cases;
}

// ---- Conditions ----

struct HardCondition {
  std::string slug, name;
  DetectorOptions detector;
};

std::vector<HardCondition> AllConditions() {
  std::vector<HardCondition> c(4);
  c[0] = {"detector", "detector", DetectorOptions()};
  c[1] = {"detector-occluded", "detector + occluded limb", DetectorOptions()};
  c[1].detector.occlude_limb = true;
  c[2] = {"studio14", "studio14", DetectorOptions()};
  c[2].detector.studio14 = true;
  c[2].detector.noise_scale = 0.1;
  c[2].detector.outlier_rate = 0.0;
  c[2].detector.confidence_from_error = false;
  c[3] = {"clean", "clean", DetectorOptions()};
  c[3].detector.noise_scale = 0.0;
  c[3].detector.outlier_rate = 0.0;
  c[3].detector.confidence_from_error = false;
  return c;
}

// The keypoint noise of (case, condition): its own stream, so that a case's input does not depend
// on which other cases or conditions run.
std::mt19937_64 CaseRng(unsigned seed, int case_id, int condition) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) ^ (static_cast<std::uint64_t>(case_id) << 8) ^
                    static_cast<std::uint64_t>(condition);
  z += 0x9e3779b97f4a7c15ull;  // splitmix64
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return std::mt19937_64(z ^ (z >> 31));
}

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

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
  BODYFIT_CHECK(suite.report_set == "report" || suite.report_set == "tune")
      << "--report-set must be tune or report, got '" << suite.report_set << "'";
  BODYFIT_CHECK(FileExists(suite.poses_file))
      << suite.poses_file << ": pose set not found (cmake --build build --target pose_sets, or --poses-file)";
  std::vector<HardCondition> conds;
  for (const HardCondition& c : AllConditions())
    if (suite.conditions.empty() || std::count(suite.conditions.begin(), suite.conditions.end(), c.slug))
      conds.push_back(c);
  for (const std::string& s : suite.conditions)
    BODYFIT_CHECK(std::count(HardConditionSlugs().begin(), HardConditionSlugs().end(), s))
        << "--hard-conditions: unknown condition '" << s << "'";

  PoseSplitStats stats;
  const std::vector<TestPose> poses = LoadTestPoses(model, suite.poses_file, suite.report_set == "tune", &stats);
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
              "CPU ms median / p90 |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (size_t ci = 0; ci < conds.size(); ++ci) {
    const HardCondition& cond = conds[ci];
    const int cond_index = static_cast<int>(
        std::find(HardConditionSlugs().begin(), HardConditionSlugs().end(), cond.slug) - HardConditionSlugs().begin());
    std::vector<double> pa12, pa24, mp, lean, leg, arm, fit2d, in2d, cpu;
    std::array<int, 2 * kNumLimbBones> bc{};
    int fails = 0;
    for (const HardCase& c : cases) {
      std::mt19937_64 rng = CaseRng(suite.seed, c.id, cond_index);
      const DetectorKeypoints det = DetectorLikeKeypoints(model, points, c.view.params, c.view.camera, cond.detector, &rng);
      FitInput input;
      input.camera = c.view.camera;
      input.keypoints = det.keypoints;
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
        const Joints24 gt = PoseBody(model, c.view.params, false).joints;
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
        DetectorOptions clean;
        clean.noise_scale = 0;
        clean.outlier_rate = 0;
        clean.confidence_from_error = false;
        const DetectorKeypoints fitted = DetectorLikeKeypoints(model, points, r.params, c.view.camera, clean, &unused);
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
                      {"truth", {{"global_orient", c.view.params.global_orient}, {"transl", c.view.params.transl},
                                 {"betas", c.view.params.betas}}}});
    }
    int flipped = 0, counted = 0;
    for (int b = 0; b < kNumLimbBones; ++b) flipped += bc[2 * b], counted += bc[2 * b + 1];
    const double flip_rate = counted ? 100.0 * flipped / counted : 0.0;
    std::printf("| %s | %zu | %d | %.1f / %.1f | %.1f / %.1f | %.1f | %.1f | %.1f | %.3f / %.3f | %.2f | %.2f | "
                "%.0f / %.0f |\n",
                cond.name.c_str(), pa12.size(), fails, Mean(pa12), Percentile(pa12, 0.5), Mean(pa24),
                Percentile(pa24, 0.5), Mean(mp), flip_rate, Mean(lean), Mean(leg), Mean(arm), Mean(fit2d), Mean(in2d),
                Percentile(cpu, 0.5), Percentile(cpu, 0.9));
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
                     {"cpu_ms_p90", Percentile(cpu, 0.9)}});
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
