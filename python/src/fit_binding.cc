// SPDX-License-Identifier: MIT
// bodyfit.fit: `bodyfit fit` from Python. The options are the CLI's (FitCommandOptions, with its
// defaults), the steps are the app's (app/fit_item.h: MakeFitContext, ItemCamera,
// ReadItemKeypoints, ItemInit, ChoosePeople, FitItemPerson) and each result is the JSON the CLI
// writes (FitResultToJson) as a dict; nothing is written.
#include <pybind11/stl.h>

#include <cmath>

#include "bindings.h"
#include "bodyfit/core/error.h"
#include "bodyfit/io/fit_json.h"
#include "bodyfit/render/image_io.h"
#include "convert.h"
#include "fit_item.h"

namespace bodyfit::python {
namespace {

// "fit" for the messages that the CLI would start with a flag's name.
void Warn(const std::string& message) {
  py::module_::import("warnings").attr("warn")(message, py::arg("stacklevel") = 3);
}

// The people of an array argument: (25, 3) -> one, (N, 25, 3) -> N.
std::vector<Eigen::Matrix<double, kBody25NumPoints, 3>> ArrayPeople(const py::object& keypoints, bool* single) {
  int n = 0;
  const std::vector<double> v = ReadBatch(keypoints, "keypoints", kBody25NumPoints, 3, &n, single);
  std::vector<Eigen::Matrix<double, kBody25NumPoints, 3>> people(n);
  for (int p = 0; p < n; ++p)
    for (int i = 0; i < kBody25NumPoints; ++i) {
      for (int c = 0; c < 3; ++c) people[p](i, c) = v[(p * kBody25NumPoints + i) * 3 + c];
      BODYFIT_CHECK(people[p](i, 2) >= 0 && people[p](i, 2) <= 1)
          << "keypoints: person " << p << ", point " << i << ": confidence " << people[p](i, 2)
          << " is outside [0, 1]";
    }
  return people;
}

py::object Fit(const py::object& keypoints, const py::object& image_size, const py::object& camera, const py::object& init,
               const std::string& prior, const py::object& image, const py::object& model, const py::object& person,
               const std::string& keypoint_format, int max_people, double min_confidence, const py::object& focal,
               const py::object& fov, const py::object& principal_point, const std::string& init_key, double init_weight,
               double init_unseen_weight, const std::string& flip, bool hypotheses, int starts, double prior_weight,
               const py::object& prior_file, double max_megapixels, double max_keypoint_mb, const std::string& lifter) {
  FitCommandOptions o;
  o.assets = ModuleAssets();
  o.model_path = model.is_none()                        ? o.assets.body_model
                 : py::isinstance<PyBodyModel>(model) ? model.cast<const PyBodyModel&>().path
                                                        : py::str(model).cast<std::string>();
  o.prior = prior;
  if (!prior_file.is_none()) o.prior_file = py::str(prior_file).cast<std::string>();
  o.prior_weight = prior_weight;
  o.lifter = lifter;
  BODYFIT_CHECK(std::isfinite(prior_weight) && prior_weight >= 0) << "prior_weight must be >= 0";
  BODYFIT_CHECK(starts >= 0 && starts <= 64) << "starts must be in 0..64";
  o.starts = starts;
  o.hypotheses = hypotheses ? "on" : "off";
  BODYFIT_CHECK(flip == "auto" || flip == "always" || flip == "never") << "flip: '" << flip << "', expected auto, always or never";
  o.flip = flip;
  o.keypoint_format = keypoint_format;
  o.max_people = max_people;
  BODYFIT_CHECK(max_people >= 0) << "max_people must be >= 0";
  o.min_confidence = min_confidence;
  o.init_key = init_key;
  o.init_weight = init_weight;
  o.init_unseen_weight = init_unseen_weight;
  BODYFIT_CHECK(std::isfinite(max_megapixels) && max_megapixels > 0) << "max_megapixels must be > 0";
  BODYFIT_CHECK(std::isfinite(max_keypoint_mb) && max_keypoint_mb > 0) << "max_keypoint_mb must be > 0";
  o.max_megapixels = max_megapixels;
  o.max_keypoint_mb = max_keypoint_mb;
  if (!person.is_none()) {
    o.person = person.cast<int>();
    BODYFIT_CHECK(o.person >= 0) << "person must be >= 0";
  }
  if (!focal.is_none()) {
    o.focal_given = true;
    o.focal = focal.cast<double>();
    BODYFIT_CHECK(std::isfinite(o.focal) && o.focal > 0) << "focal: " << o.focal << " is not a positive number";
  }
  if (!fov.is_none()) {
    o.fov_given = true;
    o.fov_deg = fov.cast<double>();
    BODYFIT_CHECK(std::isfinite(o.fov_deg) && o.fov_deg > 0 && o.fov_deg < 179) << "fov: " << o.fov_deg << " is outside (0, 179)";
  }
  if (!principal_point.is_none()) {
    o.principal_point = principal_point.cast<std::vector<double>>();
    for (double v : o.principal_point) BODYFIT_CHECK(std::isfinite(v)) << "principal_point must be finite";
  }
  // camera=: a path of an intrinsics file, or its content (a dict, or K as a 3 x 3 array).
  if (py::isinstance<py::str>(camera)) {
    o.intrinsics_path = camera.cast<std::string>();
  } else if (!camera.is_none()) {
    nlohmann::json j = PythonToJson(camera, "camera");
    if (j.is_array()) j = {{"K", j}};
    o.intrinsics_json = j.dump();
    o.intrinsics_path = "camera";
  }
  if (py::isinstance<py::str>(init)) {
    o.init_path = init.cast<std::string>();
  } else if (!init.is_none()) {
    o.init_json = PythonToJson(init, "init").dump();
    o.init_path = "init";
  }
  const std::string image_path = image.is_none() ? "" : py::str(image).cast<std::string>();
  const auto [size_w, size_h] = ImageSizeArgument(image_size);
  if (size_w > 0) o.image_size = std::to_string(size_w) + "x" + std::to_string(size_h);
  ValidateFitCommand(&o);

  const bool from_file = py::isinstance<py::str>(keypoints);
  const std::string keypoints_path = from_file ? keypoints.cast<std::string>() : "";
  int width = o.image_size_width, height = o.image_size_height;
  if (!image_path.empty()) {
    const cv::Mat photo = ReadImageWithinBudget(image_path, static_cast<int64_t>(o.max_megapixels * 1e6));
    width = photo.cols;
    height = photo.rows;
  }
  BODYFIT_CHECK(width > 0 && height > 0) << "fit: no image size: give image_size=(width, height) or image=PATH";

  const FitContext ctx = MakeFitContext(o);
  PinholeCamera cam = ItemCamera(o, width, height);
  std::vector<Eigen::Matrix<double, kBody25NumPoints, 3>> people;
  std::vector<int> chosen;
  std::vector<long long> ids;
  std::vector<std::string> messages;
  bool single = false;
  if (from_file) {
    const KeypointFile file = ReadItemKeypoints(o, image_path, keypoints_path, width, height);
    messages = file.warnings;  // what the reader skipped or clamped
    chosen = ChoosePeople(o, file, keypoints_path, &messages);
    for (int k : chosen) people.push_back(file.people[k].keypoints.points), ids.push_back(file.people[k].id);
  } else {
    people = ArrayPeople(keypoints, &single);
    for (int k = 0; k < static_cast<int>(people.size()); ++k) chosen.push_back(k), ids.push_back(-1);
    BODYFIT_CHECK(o.person < static_cast<int>(people.size())) << "person " << o.person << " but there are "
                                                              << people.size() << " people";
    if (o.person >= 0) {
      people = {people[o.person]};
      chosen = {o.person};
      ids = {-1};
    }
  }
  const std::optional<InitEstimate> estimate = ItemInit(o, ItemStem(image_path, keypoints_path), &cam);
  for (const std::string& m : messages) Warn(m);

  py::list results;
  const std::string source = from_file ? keypoints_path : "keypoints";
  for (size_t n = 0; n < people.size(); ++n) {
    FitInput input;
    input.keypoints = people[n];
    input.camera = cam;
    if (estimate) {
      input.init = &estimate->params;
      input.init_has_translation = estimate->has_translation;
    }
    FitResult r;
    {
      py::gil_scoped_release release;
      r = FitItemPerson(ctx, input, 0.0);
    }
    const std::string who = source + ": person " + std::to_string(chosen[n]);
    if (!r.ok) {
      BODYFIT_CHECK(!single) << who << ": " << r.message;
      Warn(who + " skipped: " + r.message);
      continue;
    }
    for (const std::string& w : r.warnings) Warn(who + ": " + w);
    FitRecordInfo info;
    info.model_id = ctx.model->id;
    info.model_path = o.model_path;
    info.image_path = image_path;
    info.keypoints_path = keypoints_path;
    info.prior = ctx.prior;
    info.person_index = chosen[n];
    info.person_id = ids[n];
    results.append(JsonToPython(FitResultToJson(r, input, info)));
  }
  if (single) return results[0];
  return std::move(results);
}

}  // namespace

void BindFit(py::module_& m) {
  const FitCommandOptions d;
  m.def("fit", &Fit, py::arg("keypoints"), py::arg("image_size") = py::none(), py::arg("camera") = py::none(),
        py::arg("init") = py::none(), py::arg("prior") = d.prior, py::kw_only(), py::arg("image") = py::none(),
        py::arg("model") = py::none(), py::arg("person") = py::none(), py::arg("keypoint_format") = d.keypoint_format,
        py::arg("max_people") = d.max_people, py::arg("min_confidence") = d.min_confidence,
        py::arg("focal") = py::none(), py::arg("fov") = py::none(), py::arg("principal_point") = py::none(),
        py::arg("init_key") = d.init_key, py::arg("init_weight") = d.init_weight,
        py::arg("init_unseen_weight") = d.init_unseen_weight, py::arg("flip") = d.flip,
        py::arg("hypotheses") = d.hypotheses == "on", py::arg("starts") = d.starts,
        py::arg("prior_weight") = d.prior_weight, py::arg("prior_file") = py::none(),
        py::arg("max_megapixels") = d.max_megapixels, py::arg("max_keypoint_mb") = d.max_keypoint_mb,
        py::arg("lifter") = d.lifter,
        R"(Fits the body model to 2D keypoints, as `bodyfit fit` does (same steps, same defaults), and
returns what it writes into <stem>_<person>.json, as a dict: betas, global_orient, body_pose,
transl (metres, camera frame), camera, joints_3d, keypoints, energies, final_energy, stages, flip,
hypotheses, mean_error_px, time_s, warnings, ... (README "Output"). Lists of numbers are float64
arrays (lists of equally long lists: 2-D arrays); nothing is written to disk.

keypoints   a (25, 3) array (BODY_25: x px, y px, confidence in [0, 1]) -> one dict;
            a (N, 25, 3) array -> a list of dicts, one per fitted person;
            a path of a keypoint file (any format of read_keypoints) -> a list of dicts, one per fitted
            person of the file (the people the CLI fits: `person`, else the first `max_people`,
            duplicates skipped). A person who cannot be fitted is skipped with a warning (a single
            (25, 3) array raises bodyfit.Error instead).
image_size  (width, height) px; or image=PATH, whose size is read like --image (and which picks
            the image of a COCO file).
camera      None: focal max(width, height), principal point at the centre; a path of an
            intrinsics JSON (--intrinsics); a dict {"fx", "fy", "cx", "cy"} or {"K": 3x3}; a 3x3 K.
            focal=, fov= (degrees), principal_point=(cx, cy) override it, as the flags do.
init        an initial estimate (--init): a path (JSON or .npz) or a dict with the same keys
            (smplx names, HMR2 / SPIN / CLIFF keys; README "--init"); init_key, init_weight,
            init_unseen_weight as the flags.
prior       'auto', 'gmm', 'gmm-open', 'posendf', 'posendf-open', 'l2' or 'none' (--prior),
            prior_file, prior_weight as the flags.
model       None (the default model), a path (.bfm or SMPL-family .npz) or a BodyModel.
lifter      'auto' (the shipped keypoint lifter), 'none' or a .blf path (--lifter).
Others: keypoint_format, min_confidence, flip ('auto', 'always', 'never'), hypotheses (bool),
starts, max_megapixels, max_keypoint_mb: as the flags of the same name.
Raises bodyfit.Error with the CLI's one-line message for bad input (naming the file).)");
}

}  // namespace bodyfit::python
