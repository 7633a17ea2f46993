// SPDX-License-Identifier: MIT
#include "bodyfit/keypoints/keypoints_io.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bodyfit/core/error.h"
#include "bodyfit/core/file.h"

namespace bodyfit {
namespace {

using json = nlohmann::json;

// State shared by the readers of one file: where messages point, the options, the result.
struct Reader {
  const std::string& source;
  const ReadKeypointsOptions& options;
  KeypointFile* file;
  int num_clamped = 0;       // confidences above 1 that were clamped
  double max_clamped = 0.0;  // the largest of them
  bool defaulted_scores = false;
  bool defaulted_visibility = false;
};

// A short description of a JSON value for messages: `null`, `a string ("NaN")`, ...
std::string Describe(const json& value) {
  switch (value.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::string: {
      std::string s = value.get<std::string>();
      if (s.size() > 20) s = s.substr(0, 20) + "...";
      return "a string (" + json(s).dump() + ")";
    }
    case json::value_t::boolean:
      return std::string("a boolean (") + (value.get<bool>() ? "true" : "false") + ")";
    case json::value_t::array:
      return "a list of " + std::to_string(value.size());
    case json::value_t::object:
      return "an object";
    case json::value_t::binary:
    case json::value_t::discarded:
      return "not a value";
    default:
      return "the number " + value.dump();
  }
}

// The number at `value`, or throws: "<source>: <context>[<index>] is null, expected a finite
// number". index < 0 leaves out the brackets.
double ToFiniteNumber(const json& value, const Reader& r, const std::string& context, int index) {
  const auto where = [&]() {
    return index < 0 ? context : context + "[" + std::to_string(index) + "]";
  };
  BODYFIT_CHECK(value.is_number())
      << r.source << ": " << where() << " is " << Describe(value) << ", expected a finite number";
  const double number = value.get<double>();
  BODYFIT_CHECK(std::isfinite(number))
      << r.source << ": " << where() << " is " << number << ", expected a finite number";
  return number;
}

// Checks a confidence and clamps it to [0, 1]: negative -> Error; above 1 -> 1 (counted).
double CheckConfidence(double confidence, Reader* r, const std::string& context, int point,
                       KeypointLayout layout) {
  BODYFIT_CHECK(confidence >= 0.0)
      << r->source << ": " << context << ": point " << point << " (" << PointNames(layout)[point]
      << ") has negative confidence " << confidence;
  if (confidence > 1.0) {
    ++r->num_clamped;
    r->max_clamped = std::max(r->max_clamped, confidence);
    return 1.0;
  }
  return confidence;
}

// Reads NumPoints(layout) triples x, y, c from a flat list of numbers of exactly that length.
Eigen::MatrixX3d ReadFlatTriples(const json& values, KeypointLayout layout, Reader* r,
                                 const std::string& context) {
  const int num_points = NumPoints(layout);
  assert(values.is_array() && static_cast<int>(values.size()) == 3 * num_points);
  Eigen::MatrixX3d points(num_points, 3);
  for (int i = 0; i < num_points; ++i) {
    for (int k = 0; k < 3; ++k)
      points(i, k) = ToFiniteNumber(values[3 * i + k], *r, context, 3 * i + k);
    points(i, 2) = CheckConfidence(points(i, 2), r, context, i, layout);
  }
  return points;
}

void AddPerson(KeypointLayout layout, const Eigen::MatrixX3d& points, int index_in_file, int64_t id,
               Reader* r) {
  PersonKeypoints person;
  person.keypoints.points = ConvertToBody25(layout, points);
  person.source_layout = layout;
  person.index_in_file = index_in_file;
  person.id = id;
  r->file->people.push_back(person);
}

// An integer id from `value` (a number, or the first element of a list); -1 otherwise.
int64_t IdFrom(const json& value) {
  if (value.is_array() && !value.empty()) return IdFrom(value[0]);
  if (value.is_number_integer()) return value.get<int64_t>();
  return -1;
}

// The first of `keys` that `object` has, or nullptr.
const char* FirstKey(const json& object, std::initializer_list<const char*> keys) {
  if (!object.is_object()) return nullptr;
  for (const char* key : keys) {
    if (object.contains(key)) return key;
  }
  return nullptr;
}

std::string Stem(const std::string& name) {
  const size_t slash = name.find_last_of("/\\");
  std::string base = slash == std::string::npos ? name : name.substr(slash + 1);
  const size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

std::string BaseName(const std::string& name) {
  const size_t slash = name.find_last_of("/\\");
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

// ---------------------------------------------------------------------------------- openpose

void ReadOpenPose(const json& root, Reader* r) {
  BODYFIT_CHECK(root.is_object() && root.contains("people"))
      << r->source << ": not an OpenPose file (no \"people\" list)";
  const json& people = root["people"];
  BODYFIT_CHECK(people.is_array())
      << r->source << ": \"people\" is " << Describe(people) << ", expected a list";
  for (size_t i = 0; i < people.size(); ++i) {
    const std::string label = "person " + std::to_string(i);
    const json& person = people[i];
    BODYFIT_CHECK(person.is_object())
        << r->source << ": " << label << " is " << Describe(person) << ", expected an object";
    const char* key = FirstKey(person, {"pose_keypoints_2d", "pose_keypoints"});
    BODYFIT_CHECK(key != nullptr) << r->source << ": " << label << ": no pose_keypoints_2d";
    const json& values = person[key];
    BODYFIT_CHECK(values.is_array()) << r->source << ": " << label << ": " << key << " is "
                                     << Describe(values) << ", expected a list of numbers";
    const size_t n = values.size();
    BODYFIT_CHECK(n == 3 * kBody25NumPoints || n == 3 * kCoco18NumPoints)
        << r->source << ": " << label << ": " << key << " has " << n << " values, expected "
        << 3 * kBody25NumPoints << " (BODY_25) or " << 3 * kCoco18NumPoints << " (COCO-18)";
    const KeypointLayout layout =
        n == 3 * kBody25NumPoints ? KeypointLayout::kBody25 : KeypointLayout::kCoco18;
    const Eigen::MatrixX3d points = ReadFlatTriples(values, layout, r, label + ": " + key);
    AddPerson(layout, points, static_cast<int>(i),
              person.contains("person_id") ? IdFrom(person["person_id"]) : -1, r);
  }
}

// -------------------------------------------------------------------------------------- coco

// Checks that the categories with keypoint names use COCO-17's names.
void CheckCocoCategories(const json& root, const Reader& r) {
  if (!root.contains("categories") || !root["categories"].is_array()) return;
  const std::vector<std::string>& coco17 = PointNames(KeypointLayout::kCoco17);
  for (const json& category : root["categories"]) {
    if (!category.is_object() || !category.contains("keypoints")) continue;
    const json& names = category["keypoints"];
    bool same = names.is_array() && names.size() == coco17.size();
    for (size_t i = 0; same && i < names.size(); ++i) {
      same = names[i].is_string() && names[i].get<std::string>() == coco17[i];
    }
    BODYFIT_CHECK(same) << r.source << ": category "
                        << (category.contains("id") ? category["id"].dump() : std::string("?"))
                        << " has " << (names.is_array() ? names.size() : 0)
                        << " keypoints that are not COCO-17 (nose, left_eye, ..., right_ankle)";
  }
}

// Index into images[] of the image to read, chosen by options.image / image_id, or the only one.
size_t SelectCocoImage(const json& images, const Reader& r) {
  const ReadKeypointsOptions& options = r.options;
  std::vector<std::string> names(images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    const json& image = images[i];
    BODYFIT_CHECK(image.is_object() && image.contains("id") && image["id"].is_number_integer())
        << r.source << ": images[" << i << "] has no integer \"id\"";
    if (image.contains("file_name") && image["file_name"].is_string()) {
      names[i] = image["file_name"].get<std::string>();
    }
  }
  const auto list_names = [&]() {
    std::ostringstream out;
    for (size_t i = 0; i < names.size() && i < 5; ++i) out << (i ? ", " : "") << names[i];
    if (names.size() > 5) out << ", ...";
    return out.str();
  };
  if (!options.image.empty()) {
    // Best tier wins: whole file_name, then base name, then stem.
    const std::string wanted = options.image;
    for (int tier = 0; tier < 3; ++tier) {
      std::vector<size_t> hits;
      for (size_t i = 0; i < names.size(); ++i) {
        if (names[i].empty()) continue;
        const bool hit = tier == 0   ? names[i] == wanted
                         : tier == 1 ? BaseName(names[i]) == BaseName(wanted)
                                     : Stem(names[i]) == Stem(wanted);
        if (hit) hits.push_back(i);
      }
      BODYFIT_CHECK(hits.size() <= 1) << r.source << ": " << hits.size() << " images match \""
                                      << wanted << "\"; give the whole file_name";
      if (hits.size() == 1) {
        const int64_t id = images[hits[0]]["id"].get<int64_t>();
        BODYFIT_CHECK(options.image_id < 0 || options.image_id == id)
            << r.source << ": image \"" << wanted << "\" has id " << id << ", not image_id "
            << options.image_id;
        return hits[0];
      }
    }
    BODYFIT_CHECK(false) << r.source << ": no image matches \"" << wanted << "\" (the file has "
                         << images.size() << " images: " << list_names() << ")";
  }
  if (options.image_id >= 0) {
    for (size_t i = 0; i < images.size(); ++i) {
      if (images[i]["id"].get<int64_t>() == options.image_id) return i;
    }
    BODYFIT_CHECK(false) << r.source << ": no image has id " << options.image_id;
  }
  BODYFIT_CHECK(!images.empty()) << r.source << ": \"images\" is empty";
  BODYFIT_CHECK(images.size() == 1) << r.source << ": the file has " << images.size() << " images ("
                                    << list_names() << "); choose one by file name or stem";
  return 0;
}

// COCO-WholeBody: "foot_kpts" holds 6 x (x, y, v) in BODY_25's foot order (left big toe, left
// small toe, left heel, right big toe, right small toe, right heel). Used where "foot_valid" is
// not false; v > 0 -> confidence 1, as for the body points.
void ReadWholeBodyFeet(const json& annotation, const std::string& label, Reader* r,
                       Keypoints2D* keypoints) {
  if (!annotation.contains("foot_kpts")) return;
  if (annotation.contains("foot_valid") && annotation["foot_valid"].is_boolean() &&
      !annotation["foot_valid"].get<bool>()) {
    return;
  }
  const json& values = annotation["foot_kpts"];
  constexpr int kNumFeet = kBody25NumPoints - body25::kLBigToe;  // 6
  BODYFIT_CHECK(values.is_array() && values.size() == 3 * kNumFeet)
      << r->source << ": " << label << ": foot_kpts is " << Describe(values) << ", expected "
      << 3 * kNumFeet << " numbers (COCO-WholeBody feet)";
  for (int i = 0; i < kNumFeet; ++i) {
    double xyv[3];
    for (int c = 0; c < 3; ++c) {
      xyv[c] = ToFiniteNumber(values[3 * i + c], *r, label + ": foot_kpts", 3 * i + c);
    }
    const int point = body25::kLBigToe + i;
    BODYFIT_CHECK(xyv[2] == 0.0 || xyv[2] == 1.0 || xyv[2] == 2.0)
        << r->source << ": " << label << ": foot keypoint " << i << " ("
        << Body25PointNames()[point] << ") has visibility " << xyv[2] << ", expected 0, 1 or 2";
    if (xyv[2] > 0.0) keypoints->points.row(point) << xyv[0], xyv[1], 1.0;
  }
}

void ReadCoco(const json& root, Reader* r) {
  BODYFIT_CHECK(root.is_object() && root.contains("images") && root["images"].is_array() &&
                root.contains("annotations") && root["annotations"].is_array())
      << r->source
      << ": not a COCO annotation file (expected \"images\" and \"annotations\" lists)";
  CheckCocoCategories(root, *r);
  const json& images = root["images"];
  const json& image = images[SelectCocoImage(images, *r)];
  const int64_t image_id = image["id"].get<int64_t>();
  if (image.contains("width") && image["width"].is_number_integer() && image.contains("height") &&
      image["height"].is_number_integer() && image["width"].get<int>() > 0 &&
      image["height"].get<int>() > 0) {
    const int width = image["width"].get<int>();
    const int height = image["height"].get<int>();
    if (r->options.image_width > 0 &&
        (r->options.image_width != width || r->options.image_height != height)) {
      std::ostringstream warning;
      warning << r->source << ": the options give an image size of " << r->options.image_width
              << " x " << r->options.image_height << " px, the file " << width << " x " << height
              << "; using the file's";
      r->file->warnings.push_back(warning.str());
    }
    r->file->image_width = width;
    r->file->image_height = height;
  }

  const json& annotations = root["annotations"];
  for (size_t k = 0; k < annotations.size(); ++k) {
    const json& annotation = annotations[k];
    BODYFIT_CHECK(annotation.is_object()) << r->source << ": annotations[" << k << "] is "
                                          << Describe(annotation) << ", expected an object";
    if (!annotation.contains("image_id") || IdFrom(annotation["image_id"]) != image_id) continue;
    const int64_t id = annotation.contains("id") ? IdFrom(annotation["id"]) : -1;
    const std::string label =
        id >= 0 ? "annotation " + std::to_string(id) : "annotations[" + std::to_string(k) + "]";
    if (!annotation.contains("keypoints")) {
      r->file->warnings.push_back(r->source + ": " + label + ": no keypoints, skipped");
      continue;
    }
    const json& values = annotation["keypoints"];
    BODYFIT_CHECK(values.is_array()) << r->source << ": " << label << ": keypoints is "
                                     << Describe(values) << ", expected a list of numbers";
    BODYFIT_CHECK(values.size() == 3 * kCoco17NumPoints)
        << r->source << ": " << label << ": keypoints has " << values.size() << " values, expected "
        << 3 * kCoco17NumPoints << " (COCO-17)";
    Eigen::MatrixX3d points(kCoco17NumPoints, 3);
    int num_labelled = 0;
    for (int i = 0; i < kCoco17NumPoints; ++i) {
      for (int c = 0; c < 3; ++c) {
        points(i, c) = ToFiniteNumber(values[3 * i + c], *r, label + ": keypoints", 3 * i + c);
      }
      const double v = points(i, 2);
      BODYFIT_CHECK(v == 0.0 || v == 1.0 || v == 2.0)
          << r->source << ": " << label << ": keypoint " << i << " ("
          << PointNames(KeypointLayout::kCoco17)[i] << ") has visibility " << v
          << ", expected 0, 1 or 2";
      // v = 1 (labelled but hidden) and v = 2 (visible) are both exact labels: confidence 1.
      points(i, 2) = v > 0.0 ? 1.0 : 0.0;
      if (v > 0.0) ++num_labelled;
    }
    const bool zero_count = annotation.contains("num_keypoints") &&
                            annotation["num_keypoints"].is_number() &&
                            annotation["num_keypoints"].get<double>() == 0.0;
    if (zero_count || num_labelled == 0) {
      r->file->warnings.push_back(r->source + ": " + label + ": no labelled keypoints (" +
                                  (zero_count ? "num_keypoints 0" : "all v = 0") + "), skipped");
      continue;
    }
    AddPerson(KeypointLayout::kCoco17, points, static_cast<int>(k), id, r);
    ReadWholeBodyFeet(annotation, label, r, &r->file->people.back().keypoints);
  }
}

// --------------------------------------------------------------------------------- coco-list

// One COCO-17 detection entry -> 17 x 3 points (see the header for the accepted shapes).
Eigen::MatrixX3d ReadCocoListEntry(const json& entry, Reader* r, const std::string& label) {
  BODYFIT_CHECK(entry.is_object() && entry.contains("keypoints"))
      << r->source << ": " << label << ": "
      << (entry.is_object() ? "no \"keypoints\""
                            : "is " + Describe(entry) + ", expected an object with \"keypoints\"");
  const json& keypoints = entry["keypoints"];
  BODYFIT_CHECK(keypoints.is_array()) << r->source << ": " << label << ": keypoints is "
                                      << Describe(keypoints) << ", expected a list";
  const std::string context = label + ": keypoints";
  if (keypoints.empty() || !keypoints[0].is_array()) {
    BODYFIT_CHECK(keypoints.size() == 3 * kCoco17NumPoints)
        << r->source << ": " << context << " has " << keypoints.size() << " values, expected "
        << 3 * kCoco17NumPoints << " (17 x [x, y, score], COCO-17)";
    return ReadFlatTriples(keypoints, KeypointLayout::kCoco17, r, context);
  }
  BODYFIT_CHECK(keypoints.size() == kCoco17NumPoints)
      << r->source << ": " << context << " has " << keypoints.size() << " points, expected "
      << kCoco17NumPoints << " (COCO-17)";
  const json* scores = entry.contains("keypoint_scores") ? &entry["keypoint_scores"] : nullptr;
  if (scores != nullptr) {
    BODYFIT_CHECK(scores->is_array() && scores->size() == kCoco17NumPoints)
        << r->source << ": " << label << ": keypoint_scores is " << Describe(*scores)
        << ", expected " << kCoco17NumPoints << " numbers";
  }
  Eigen::MatrixX3d points(kCoco17NumPoints, 3);
  for (int i = 0; i < kCoco17NumPoints; ++i) {
    const json& point = keypoints[i];
    BODYFIT_CHECK(point.is_array() && (point.size() == 2 || point.size() == 3))
        << r->source << ": " << context << "[" << i << "] is " << Describe(point)
        << ", expected [x, y] or [x, y, score]";
    const std::string point_context = context + "[" + std::to_string(i) + "]";
    points(i, 0) = ToFiniteNumber(point[0], *r, point_context, 0);
    points(i, 1) = ToFiniteNumber(point[1], *r, point_context, 1);
    if (point.size() == 3) {
      points(i, 2) = ToFiniteNumber(point[2], *r, point_context, 2);
    } else if (scores != nullptr) {
      points(i, 2) = ToFiniteNumber((*scores)[i], *r, label + ": keypoint_scores", i);
    } else {
      points(i, 2) = 1.0;
      r->defaulted_scores = true;
    }
    points(i, 2) = CheckConfidence(points(i, 2), r, context, i, KeypointLayout::kCoco17);
  }
  return points;
}

void ReadCocoList(const json& root, Reader* r) {
  const json* list = &root;
  std::string prefix;
  if (root.is_object()) {
    const char* key = FirstKey(root, {"people", "predictions", "instances", "instance_info"});
    BODYFIT_CHECK(key != nullptr)
        << r->source << ": not a coco-list file (expected a list of detections, or an object "
        << "with \"people\", \"predictions\", \"instances\" or \"instance_info\")";
    list = &root[key];
  }
  BODYFIT_CHECK(list->is_array()) << r->source << ": the list of detections is " << Describe(*list)
                                  << ", expected a list";
  // One list per image: [[entry, ...], ...] or [{"frame_id": .., "instances": [...]}, ...].
  const auto is_image_list = [](const json& item) {
    return item.is_array() ||
           (item.is_object() && item.contains("instances") && !item.contains("keypoints"));
  };
  if (!list->empty() && is_image_list((*list)[0])) {
    const int num_images = static_cast<int>(list->size());
    int index = r->options.image_index;
    if (index < 0) {
      BODYFIT_CHECK(num_images == 1) << r->source << ": the file has keypoints for " << num_images
                                     << " images; choose one with the image index option";
      index = 0;
    }
    BODYFIT_CHECK(index < num_images)
        << r->source << ": image index " << index << " is out of range (the file has " << num_images
        << " images)";
    const json& item = (*list)[index];
    BODYFIT_CHECK(is_image_list(item)) << r->source << ": image " << index << " is "
                                       << Describe(item) << ", expected a list of detections";
    list = item.is_array() ? &item : &item["instances"];
    BODYFIT_CHECK(list->is_array()) << r->source << ": image " << index << ": instances is "
                                    << Describe(*list) << ", expected a list";
    prefix = "image " + std::to_string(index) + ": ";
  }

  // image_id: a filter when asked for; otherwise the entries must not mix images.
  std::set<int64_t> image_ids;
  for (const json& entry : *list) {
    if (entry.is_object() && entry.contains("image_id"))
      image_ids.insert(IdFrom(entry["image_id"]));
  }
  const int64_t wanted_id = r->options.image_id;
  if (wanted_id < 0) {
    std::ostringstream ids;
    for (int64_t id : image_ids) ids << (ids.tellp() > 0 ? ", " : "") << id;
    BODYFIT_CHECK(image_ids.size() <= 1)
        << r->source << ": the entries belong to " << image_ids.size() << " images (image_id "
        << ids.str() << "); choose one with the image_id option";
  } else {
    BODYFIT_CHECK(!image_ids.empty()) << r->source << ": the entries have no \"image_id\" to "
                                      << "choose image_id " << wanted_id << " by";
    if (image_ids.count(wanted_id) == 0) {
      r->file->warnings.push_back(r->source + ": no entry has image_id " +
                                  std::to_string(wanted_id) + "; no people read");
    }
  }

  for (size_t i = 0; i < list->size(); ++i) {
    const json& entry = (*list)[i];
    if (wanted_id >= 0 && !(entry.is_object() && entry.contains("image_id") &&
                            IdFrom(entry["image_id"]) == wanted_id)) {
      continue;
    }
    const std::string label = prefix + "person " + std::to_string(i);
    const Eigen::MatrixX3d points = ReadCocoListEntry(entry, r, label);
    const char* id_key = FirstKey(entry, {"id", "track_id"});
    AddPerson(KeypointLayout::kCoco17, points, static_cast<int>(i),
              id_key != nullptr ? IdFrom(entry[id_key]) : -1, r);
  }
  if (r->defaulted_scores) {
    r->file->warnings.push_back(r->source +
                                ": no keypoint_scores for [x, y] points; confidence set to 1");
  }
}

// --------------------------------------------------------------------------------- mediapipe

bool IsLandmark(const json& item) { return item.is_object() && item.contains("x"); }

const json* LandmarksOf(const json& object) {
  const char* key = FirstKey(object, {"landmarks", "pose_landmarks"});
  return key == nullptr ? nullptr : &object[key];
}

void ReadMediaPipePerson(const json& landmarks, int index, Reader* r) {
  const std::string label = "person " + std::to_string(index);
  BODYFIT_CHECK(landmarks.is_array()) << r->source << ": " << label << ": landmarks is "
                                      << Describe(landmarks) << ", expected a list";
  BODYFIT_CHECK(landmarks.size() == kMediaPipePoseNumPoints)
      << r->source << ": " << label << ": " << landmarks.size() << " landmarks, expected "
      << kMediaPipePoseNumPoints << " (MediaPipe Pose)";
  const double width = r->options.image_width;
  const double height = r->options.image_height;
  Eigen::MatrixX3d points(kMediaPipePoseNumPoints, 3);
  for (int i = 0; i < kMediaPipePoseNumPoints; ++i) {
    const json& landmark = landmarks[i];
    const std::string context = label + ": landmark " + std::to_string(i);
    BODYFIT_CHECK(landmark.is_object() && landmark.contains("x") && landmark.contains("y"))
        << r->source << ": " << context << " is " << Describe(landmark)
        << ", expected an object with x and y";
    points(i, 0) = ToFiniteNumber(landmark["x"], *r, context + " x", -1) * width;
    points(i, 1) = ToFiniteNumber(landmark["y"], *r, context + " y", -1) * height;
    const char* key = FirstKey(landmark, {"visibility", "presence"});
    if (key != nullptr) {
      points(i, 2) = ToFiniteNumber(landmark[key], *r, context + " " + key, -1);
    } else {
      points(i, 2) = 1.0;
      r->defaulted_visibility = true;
    }
    points(i, 2) = CheckConfidence(points(i, 2), r, label, i, KeypointLayout::kMediaPipePose33);
  }
  AddPerson(KeypointLayout::kMediaPipePose33, points, index, -1, r);
}

void ReadMediaPipe(const json& root, Reader* r) {
  BODYFIT_CHECK(r->options.image_width > 0 && r->options.image_height > 0)
      << r->source << ": MediaPipe landmarks are normalised to [0, 1]; the image size is needed "
      << "to convert them to pixels (give the image width and height)";
  // Collect the landmark lists, one per person.
  std::vector<const json*> people;
  const json* list = &root;
  if (root.is_object()) {
    list = LandmarksOf(root);
    BODYFIT_CHECK(list != nullptr) << r->source << ": not a MediaPipe file (no \"landmarks\")";
    BODYFIT_CHECK(list->is_array())
        << r->source << ": landmarks is " << Describe(*list) << ", expected a list";
  }
  BODYFIT_CHECK(list->is_array()) << r->source << ": not a MediaPipe file (expected landmarks)";
  if (!list->empty() && IsLandmark((*list)[0])) {
    people.push_back(list);
  } else {
    for (size_t i = 0; i < list->size(); ++i) {
      const json& person = (*list)[i];
      const json* landmarks = person.is_array() ? &person : LandmarksOf(person);
      BODYFIT_CHECK(landmarks != nullptr)
          << r->source << ": person " << i << " is " << Describe(person)
          << ", expected a list of landmarks or an object with \"landmarks\"";
      people.push_back(landmarks);
    }
  }
  for (size_t i = 0; i < people.size(); ++i)
    ReadMediaPipePerson(*people[i], static_cast<int>(i), r);
  if (r->defaulted_visibility) {
    r->file->warnings.push_back(r->source + ": landmarks without visibility; confidence set to 1");
  }
}

// ---------------------------------------------------------------------------------- dispatch

// The format of a parsed file for "auto" (see the header), or throws.
std::string DetectFormat(const json& root, const std::string& source) {
  if (root.is_object()) {
    if (root.contains("annotations")) return "coco";
    if (root.contains("people")) {
      const json& people = root["people"];
      if (people.is_array() && !people.empty() && people[0].is_object()) {
        if (FirstKey(people[0], {"pose_keypoints_2d", "pose_keypoints"})) return "openpose";
        if (people[0].contains("keypoints")) return "coco-list";
      }
      return "openpose";
    }
    if (FirstKey(root, {"predictions", "instances", "instance_info"})) return "coco-list";
    if (LandmarksOf(root) != nullptr) return "mediapipe";
  } else if (root.is_array()) {
    // Look at the first object, through nested lists (at most three deep).
    const json* item = &root;
    for (int depth = 0; depth < 3 && item->is_array() && !item->empty(); ++depth)
      item = &(*item)[0];
    if (item->is_array()) return "coco-list";  // only empty lists: no people
    if (item->is_object()) {
      if (item->contains("keypoints") || item->contains("instances")) return "coco-list";
      if (IsLandmark(*item) || LandmarksOf(*item) != nullptr) return "mediapipe";
    }
  }
  BODYFIT_CHECK(false) << source << ": cannot tell the keypoint format (expected OpenPose "
                       << "\"people\", COCO \"annotations\", a list of COCO-17 detections or "
                       << "MediaPipe landmarks); give the format explicitly";
  return "";
}

bool IsKnownFormat(const std::string& format) {
  const std::vector<std::string>& formats = KeypointFormats();
  return std::find(formats.begin(), formats.end(), format) != formats.end();
}

void CheckFormat(const std::string& format, const std::string& source) {
  BODYFIT_CHECK(IsKnownFormat(format))
      << source << ": unknown keypoint format \"" << format
      << "\" (expected auto, openpose, coco, coco-list or mediapipe)";
}

// nlohmann's message without its "[json.exception.parse_error.101] " prefix.
std::string StripNlohmannPrefix(const std::string& what) {
  const size_t end = what.rfind("] ", 40);
  return what.compare(0, 1, "[") == 0 && end != std::string::npos ? what.substr(end + 2) : what;
}

}  // namespace

void ReadKeypointsOptions::Validate() const {
  BODYFIT_CHECK(image_width >= 0 && image_height >= 0)
      << "keypoint options: image size " << image_width << " x " << image_height
      << " px must not be negative";
  BODYFIT_CHECK((image_width == 0) == (image_height == 0))
      << "keypoint options: image size " << image_width << " x " << image_height
      << " px: give both width and height, or neither";
  BODYFIT_CHECK(image_index >= -1)
      << "keypoint options: image index " << image_index << " must be >= 0 (or -1: unset)";
}

const std::vector<std::string>& KeypointFormats() {
  static const std::vector<std::string> formats = {"auto", "openpose", "coco", "coco-list",
                                                   "mediapipe"};
  return formats;
}

KeypointFile ParseKeypoints(const std::string& json_text, const std::string& source_name,
                            const std::string& format, const ReadKeypointsOptions& options) {
  options.Validate();
  CheckFormat(format, source_name);
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    BODYFIT_CHECK(false) << source_name << ": malformed JSON at byte " << e.byte << ": "
                         << StripNlohmannPrefix(e.what());
  } catch (const json::exception& e) {
    // E.g. out_of_range.406 "number overflow parsing '1e400'": not a finite number.
    BODYFIT_CHECK(false) << source_name << ": invalid JSON: " << StripNlohmannPrefix(e.what())
                         << " (numbers must be finite)";
  }

  KeypointFile file;
  file.format = format == "auto" ? DetectFormat(root, source_name) : format;
  file.image_width = options.image_width;
  file.image_height = options.image_height;
  Reader reader{source_name, options, &file};
  try {
    if (file.format == "openpose") {
      ReadOpenPose(root, &reader);
    } else if (file.format == "coco") {
      ReadCoco(root, &reader);
    } else if (file.format == "coco-list") {
      ReadCocoList(root, &reader);
    } else {
      ReadMediaPipe(root, &reader);
    }
  } catch (const json::exception& e) {
    // The readers check types before they access values; this is a safety net.
    BODYFIT_CHECK(false) << source_name << ": unexpected " << file.format
                         << " structure: " << StripNlohmannPrefix(e.what());
  }
  if (reader.num_clamped > 0) {
    std::ostringstream warning;
    warning << source_name << ": " << reader.num_clamped << " confidence"
            << (reader.num_clamped > 1 ? "s" : "") << " above 1 clamped to 1 (largest "
            << reader.max_clamped << ")";
    file.warnings.push_back(warning.str());
  }
  return file;
}

KeypointFile ReadKeypoints(const std::string& path, const std::string& format,
                           const ReadKeypointsOptions& options) {
  options.Validate();
  CheckFormat(format, path);
  return ParseKeypoints(ReadFileToString(path, options.max_file_bytes), path, format, options);
}

}  // namespace bodyfit
