// SPDX-License-Identifier: MIT
// make_lifter_data: training and tuning data for the keypoint lifter (README here). Synthetic
// views of mocap poses: a pose of the set's train (or validation) split, a random shape, a look-at
// camera from the full circle and from above, and detector-like keypoints at a random noise level,
// outlier rate, occlusion and layout; or the hard benchmark's own cases of its tune set (all four
// conditions), to tune and check on. Writes one JSON header line and float32 records:
// input (kLifterInputs), target (kLifterOutputs), then condition and category ids.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "bench/bench_poses.h"  // tools/bench
#include "bench/hard_cases.h"
#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"
#include "bodyfit/fit/lifter.h"
#include "bodyfit/fit/model_points.h"
#include "bodyfit/geometry/rotation.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/skeleton.h"

namespace bodyfit {
namespace {

struct Record {
  std::array<float, kLifterInputs> x;
  std::array<float, kLifterOutputs> y;
  float condition = -1, category = -1;
};

// A detector of random quality: exact (15 %), studio14 (15 %, small noise, confidence 1), or
// detector-like with noise 0.1-0.9 x the benchmark's sigmas, outliers 0-8 %, an occluded limb in
// `occlude_share` of them (0.3 for the shipped lifter) and confidences 1 in a quarter (else
// falling with the error).
DetectorOptions RandomDetector(double occlude_share, std::mt19937_64* rng, int* kind) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double u = unit(*rng);
  DetectorOptions d;
  if (u < 0.15) {
    *kind = 3;
    return ExactDetector();
  }
  if (u < 0.30) {
    *kind = 2;
    d.studio14 = true;
    d.noise_scale = 0.25 * unit(*rng);
    d.outlier_rate = 0.0;
    d.confidence_from_error = false;
    return d;
  }
  *kind = 0;
  d.noise_scale = 0.1 + 0.8 * unit(*rng);
  d.outlier_rate = 0.08 * unit(*rng);
  d.occlude_limb = unit(*rng) < occlude_share;
  d.confidence_from_error = unit(*rng) >= 0.25;  // a quarter with every given point at confidence 1
  if (d.occlude_limb) *kind = 1;
  return d;
}

int Main(int argc, char** argv) {
  CLI::App app{"make_lifter_data: synthetic keypoints -> pose records for the keypoint lifter"};
  std::string model_path = std::string(BODYFIT_ASSETS_DIR) + "/body_model/bodyfit_neutral.bfm";
  std::string poses_file = "build/pose_sets/pose_set_all.bps", split = "train", out, hard_set;
  int samples = 100000, cases = 200;
  double drop_share = 0.25, occlude_share = 0.3, mix_share = 0.0;
  unsigned seed = 1;
  app.add_option("--model", model_path, "body model (.bfm)");
  app.add_option("--poses-file", poses_file, "pose set (.bps)");
  app.add_option("--split", split, "pose split of the random samples: train or validation");
  app.add_option("--samples", samples, "random samples")->check(CLI::Range(1, 100000000));
  app.add_option("--hard-set", hard_set, "instead: the hard benchmark's cases of this set (tune or report)");
  app.add_option("--cases", cases, "hard cases (with --hard-set), each in all four conditions");
  app.add_option("--seed", seed, "random seed");
  app.add_option("--drop-share", drop_share, "share of the random samples with random points missing");
  app.add_option("--occlude-share", occlude_share, "share of the detector-like samples with an occluded limb");
  app.add_option("--mix-share", mix_share,
                 "share of the random samples whose legs (hips, knees, ankles, feet) come from a second random pose");
  app.add_option("--out", out, "output file")->required();
  CLI11_PARSE(app, argc, argv);

  const BodyModel model = LoadBodyModel(model_path);
  const Body25ModelPoints points = MakeBody25ModelPoints(model);
  std::vector<Record> records;
  std::mt19937_64 rng(seed * 1000003ull + 17);
  if (!hard_set.empty()) {
    PoseSplitStats stats;
    const std::vector<TestPose> poses = LoadTestPoses(model, poses_file, hard_set, &stats);
    int failures = 0;
    const std::vector<HardCase> hc = MakeCases(model, poses, cases, seed, &failures);
    const std::vector<HardCondition> conds = AllConditions();
    for (size_t ci = 0; ci < conds.size(); ++ci)
      for (const HardCase& c : hc) {
        std::mt19937_64 r = CaseRng(seed, c.id, static_cast<int>(ci));
        const DetectorKeypoints det = DetectorLikeKeypoints(model, points, c.view.params, c.view.camera,
                                                            conds[ci].detector, &r);
        const LifterInput in = MakeLifterInput(det.keypoints, c.view.camera, 0.1);
        if (!in.ok) continue;
        records.push_back({in.x, LifterTarget(c.view.params), static_cast<float>(ci),
                           static_cast<float>(static_cast<int>(c.pose.category))});
      }
  } else {
    BODYFIT_CHECK(split == "train" || split == "validation") << "--split must be train or validation";
    const PoseSet set = LoadPoseSet(poses_file);
    const std::vector<int> idx = SplitIndices(set, split);
    BODYFIT_CHECK(!idx.empty()) << poses_file << ": no poses in split " << split;
    std::uniform_int_distribution<size_t> pick(0, idx.size() - 1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> normal(0.0, 1.0);
    LookAtCameraOptions wide;  // wider than the benchmark's cameras
    wide.elevation_min_deg = -20;
    wide.elevation_max_deg = 55;
    wide.distance_min_m = 1.8;
    wide.distance_max_m = 8.0;
    wide.hfov_min_deg = 30;
    wide.hfov_max_deg = 75;
    wide.max_tries = 60;
    int failed = 0;
    while (static_cast<int>(records.size()) < samples) {
      const PoseRecord& pr = set.poses[idx[pick(rng)]];
      BodyParams world;
      RecordJointRotations(pr, world.body_pose.data());
      if (mix_share > 0 && unit(rng) < mix_share) {
        // Pose mixing: the legs' rotations of another pose of the split (body_pose holds joints 1..23).
        BodyParams other;
        RecordJointRotations(set.poses[idx[pick(rng)]], other.body_pose.data());
        for (const int j : {kLeftHip, kRightHip, kLeftKnee, kRightKnee, kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot})
          for (int k = 0; k < 3; ++k) world.body_pose[3 * (j - 1) + k] = other.body_pose[3 * (j - 1) + k];
      }
      const Eigen::Vector3d w = RotationMatrixToAngleAxis(RecordTilt(pr));
      world.global_orient = {w.x(), w.y(), w.z()};
      for (double& b : world.betas) b = 0.8 * normal(rng);
      LookAtCameraOptions cam = wide;
      cam.min_limb_depth_fraction = unit(rng) < 0.5 ? 0.5 : 0.0;
      const LookAtView view = SampleLookAtView(model, world, cam, &rng);
      if (!view.ok) {
        ++failed;
        continue;
      }
      int kind = 0;
      DetectorKeypoints det =
          DetectorLikeKeypoints(model, points, view.params, view.camera, RandomDetector(occlude_share, &rng, &kind), &rng);
      // Random points missing (a quarter of the samples, each point with probability up to 0.3).
      if (drop_share > 0 && unit(rng) < drop_share) {
        const double p = 0.3 * unit(rng);
        for (int i = 0; i < 25; ++i)
          if (unit(rng) < p) det.keypoints(i, 2) = 0.0;
      }
      const LifterInput in = MakeLifterInput(det.keypoints, view.camera, 0.1);
      if (!in.ok) continue;
      records.push_back({in.x, LifterTarget(view.params), static_cast<float>(kind), -1.0f});
      if (records.size() % 20000 == 0) std::fprintf(stderr, "%zu records (%d camera failures)\n", records.size(), failed);
    }
  }
  nlohmann::json header;
  header["format"] = "bodyfit lifter data v1";
  header["inputs"] = kLifterInputs;
  header["outputs"] = kLifterOutputs;
  header["records"] = records.size();
  header["record_floats"] = kLifterInputs + kLifterOutputs + 2;
  header["model"] = model.id;
  header["poses_file"] = poses_file;
  header["split"] = hard_set.empty() ? split : "hard " + hard_set;
  header["seed"] = seed;
  header["drop_share"] = drop_share;
  header["occlude_share"] = occlude_share;
  header["mix_share"] = mix_share;
  std::vector<double> jt(model.j_template.data(), model.j_template.data() + 72);
  header["j_template"] = jt;
  header["parents"] = std::vector<int>(kJointParents.begin(), kJointParents.end());
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    BODYFIT_CHECK(f) << out << ": cannot write";
    const std::string h = header.dump() + "\n";
    f.write(h.data(), static_cast<std::streamsize>(h.size()));
    for (const Record& r : records) {
      f.write(reinterpret_cast<const char*>(r.x.data()), sizeof(float) * kLifterInputs);
      f.write(reinterpret_cast<const char*>(r.y.data()), sizeof(float) * kLifterOutputs);
      f.write(reinterpret_cast<const char*>(&r.condition), sizeof(float));
      f.write(reinterpret_cast<const char*>(&r.category), sizeof(float));
    }
    BODYFIT_CHECK(f) << out << ": write failed";
  }
  std::rename(tmp.c_str(), out.c_str());
  std::printf("%s: %zu records\n", out.c_str(), records.size());
  return 0;
}

}  // namespace
}  // namespace bodyfit

int main(int argc, char** argv) {
  try {
    return bodyfit::Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_lifter_data: %s\n", e.what());
    return 1;
  }
}
