// SPDX-License-Identifier: MIT
#include "bodyfit/io/fit_json.h"

#include <cmath>

#include "bodyfit/keypoints/layouts.h"
#include "bodyfit/model/skeleton.h"

namespace bodyfit {

nlohmann::json FitResultToJson(const FitResult& r, const FitInput& input, const FitRecordInfo& info) {
  using json = nlohmann::json;
  json j;
  j["schema"] = "bodyfit-fit";
  j["schema_version"] = kFitJsonSchemaVersion;
  j["model"] = {{"id", info.model_id}, {"file", info.model_path}};
  j["image"] = {{"path", info.image_path}, {"width", input.camera.width}, {"height", input.camera.height}};
  j["keypoints_file"] = info.keypoints_path;
  j["person"] = info.person_index;
  if (info.person_id >= 0) j["person_id"] = info.person_id;
  j["prior"] = info.prior;
  j["betas"] = std::vector<double>(r.params.betas.begin(), r.params.betas.end());
  j["global_orient"] = r.params.global_orient;
  j["body_pose"] = r.params.body_pose;
  j["transl"] = r.params.transl;
  j["camera"] = {{"model", "pinhole"},          {"fx", input.camera.fx}, {"fy", input.camera.fy},
                 {"cx", input.camera.cx},       {"cy", input.camera.cy}, {"width", input.camera.width},
                 {"height", input.camera.height}, {"frame", "OpenCV: x right, y down, z forward; metres"}};
  json joints = json::array();
  for (int k = 0; k < kNumJoints; ++k)
    joints.push_back({{"name", JointNames()[k]},
                      {"position", {r.joints_in_cam(k, 0), r.joints_in_cam(k, 1), r.joints_in_cam(k, 2)}}});
  j["joints_3d"] = joints;
  json kps = json::array();
  for (int i = 0; i < kBody25NumPoints; ++i) {
    const double dx = r.projected(i, 0) - input.keypoints(i, 0), dy = r.projected(i, 1) - input.keypoints(i, 1);
    kps.push_back({{"name", Body25PointNames()[i]},
                   {"input", {input.keypoints(i, 0), input.keypoints(i, 1), input.keypoints(i, 2)}},
                   {"projected", {r.projected(i, 0), r.projected(i, 1)}},
                   {"residual_px", std::hypot(dx, dy)},
                   {"used", r.used[i]}});
  }
  j["keypoints"] = kps;
  j["mean_error_px"] = r.mean_error_px;
  j["energies"] = r.energies;
  j["final_energy"] = r.final_energy;
  json stages = json::array();
  for (const StageReport& s : r.stages)
    stages.push_back({{"name", s.name},
                      {"iterations", s.iterations},
                      {"seconds", s.seconds},
                      {"initial_energy", s.initial_energy},
                      {"final_energy", s.final_energy},
                      {"termination", s.termination}});
  j["stages"] = stages;
  json attempts = json::array();
  for (const FitAttempt& a : r.attempts)
    attempts.push_back({{"orientation", a.orientation}, {"start", a.start}, {"final_energy", a.final_energy}});
  j["flip"] = {{"decision", r.flip_decision}, {"attempts", attempts}};
  // Limb-depth hypotheses screened (FitOptions::hypotheses); null where a stage did not run.
  auto number = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  json hypotheses = json::array();
  for (const HypothesisReport& h : r.hypotheses)
    hypotheses.push_back({{"orientation", h.orientation},
                          {"start", h.start},
                          {"name", h.name},
                          {"score", number(h.score)},
                          {"screen_energy", number(h.screen_energy)},
                          {"final_energy", number(h.final_energy)}});
  j["hypotheses"] = hypotheses;
  j["initial_depth"] = r.initial_depth;
  j["time_s"] = r.seconds;
  j["warnings"] = r.warnings;
  return j;
}

}  // namespace bodyfit
