// SPDX-License-Identifier: MIT
#include "bodyfit/render/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "bodyfit/keypoints/layouts.h"
#include "bodyfit/model/lbs.h"

namespace bodyfit {
namespace {

cv::Vec3f ToUnitColour(const cv::Scalar& bgr) {
  return cv::Vec3f(static_cast<float>(bgr[0] / 255.0), static_cast<float>(bgr[1] / 255.0),
                   static_cast<float>(bgr[2] / 255.0));
}

bool Fitted(const DrawnPerson& p) { return p.input != nullptr && p.result != nullptr && p.result->ok; }

// Renders the meshes at `factor` x supersampling inside `roi` (output pixels) and returns that
// part of the raster: colour is the covered-area average of the shaded colour (premultiplied by
// coverage), coverage in [0, 1], and the id of each output pixel (nearest sample, -1 where empty).
// Only the region the meshes can cover is rasterised, so memory follows the people, not the photo
// (a 24 MP photo with one person: a few hundred MB less).
struct Composited {
  cv::Rect roi;      // in output pixels; colour/coverage/id are roi-sized (empty: nothing drawn)
  cv::Mat colour;    // CV_32FC3 premultiplied
  cv::Mat coverage;  // CV_32F
  cv::Mat id;        // CV_32S
};

// The image region the meshes project into, padded by `pad` px: the whole image when a vertex is
// at or behind the near plane (its clipped triangles can reach anywhere).
cv::Rect MeshRegion(const PinholeCamera& camera, int width, int height, const std::vector<RasterMesh>& meshes,
                    const RasterOptions& raster_options, int pad) {
  const cv::Rect image(0, 0, width, height);
  double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  for (const RasterMesh& m : meshes) {
    const RowMatrixX3d& V = *m.vertices_in_cam;
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      const double z = V(i, 2);
      if (!(z > raster_options.near_m)) return image;
      const double u = camera.cx + camera.fx * V(i, 0) / z, v = camera.cy + camera.fy * V(i, 1) / z;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
  }
  if (u1 < u0) return cv::Rect();
  const double lo_x = std::max(u0 - pad, -1.0), hi_x = std::min(u1 + pad, width + 1.0);
  const double lo_y = std::max(v0 - pad, -1.0), hi_y = std::min(v1 + pad, height + 1.0);
  if (hi_x < lo_x || hi_y < lo_y) return cv::Rect();
  const int x0 = static_cast<int>(std::floor(lo_x)), y0 = static_cast<int>(std::floor(lo_y));
  const int x1 = static_cast<int>(std::ceil(hi_x)), y1 = static_cast<int>(std::ceil(hi_y));
  return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) & image;
}

Composited RenderAt(const PinholeCamera& camera, int width, int height, const std::vector<RasterMesh>& meshes,
                    int factor, const RasterOptions& raster_options) {
  Composited out;
  out.roi = MeshRegion(camera, width, height, meshes, raster_options, /*pad=*/8);
  if (out.roi.empty()) return out;
  PinholeCamera scaled = ScaledCamera(camera, factor);
  scaled.cx -= factor * out.roi.x;
  scaled.cy -= factor * out.roi.y;
  const int w = out.roi.width, h = out.roi.height;
  const Raster r = RasterizeMeshes(scaled, factor * w, factor * h, meshes, raster_options);
  cv::Mat covered;
  cv::Mat(r.id >= 0).convertTo(covered, CV_32F, 1.0 / 255.0);
  if (factor == 1) {
    out.colour = r.colour;
    out.coverage = covered;
    out.id = r.id;
    return out;
  }
  cv::resize(r.colour, out.colour, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::resize(covered, out.coverage, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  out.id = cv::Mat(h, w, CV_32S);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out.id.at<int>(y, x) = r.id.at<int>(factor * y + factor / 2, factor * x + factor / 2);
  return out;
}

// Blends the composited meshes into the canvas with opacity `a`.
void Blend(const Composited& c, float a, cv::Mat* canvas) {
  for (int y = 0; y < c.roi.height; ++y) {
    cv::Vec3b* row = canvas->ptr<cv::Vec3b>(c.roi.y + y) + c.roi.x;
    const cv::Vec3f* col = c.colour.ptr<cv::Vec3f>(y);
    const float* cov = c.coverage.ptr<float>(y);
    for (int x = 0; x < c.roi.width; ++x) {
      if (cov[x] <= 0.0f) continue;
      for (int ch = 0; ch < 3; ++ch)
        row[x][ch] = cv::saturate_cast<uchar>(row[x][ch] * (1.0f - a * cov[x]) + 255.0f * a * col[x][ch]);
    }
  }
}

int Factor(const OverlayOptions& o, int width, int height) {
  return std::max(width, height) > 2000 ? 1 : std::clamp(o.supersample, 1, 4);
}

// Pixels on the boundary of each id region (4-neighbourhood), painted opaque; `id` covers `roi`
// of the canvas.
void DrawOutline(const cv::Mat& id, const cv::Rect& roi, int thickness, const std::vector<cv::Scalar>& colours,
                 cv::Mat* canvas) {
  for (int y = 0; y < id.rows; ++y)
    for (int x = 0; x < id.cols; ++x) {
      const int i = id.at<int>(y, x);
      if (i < 0) continue;
      bool edge = false;
      for (int d = 1; d <= thickness && !edge; ++d)
        edge = x < d || y < d || x + d >= id.cols || y + d >= id.rows || id.at<int>(y, x - d) != i ||
               id.at<int>(y, x + d) != i || id.at<int>(y - d, x) != i || id.at<int>(y + d, x) != i;
      if (!edge) continue;
      const cv::Scalar& c = colours[i];
      canvas->at<cv::Vec3b>(roi.y + y, roi.x + x) = cv::Vec3b(cv::saturate_cast<uchar>(0.55 * c[0]), cv::saturate_cast<uchar>(0.55 * c[1]),
                                              cv::saturate_cast<uchar>(0.55 * c[2]));
    }
}

cv::Mat ToBgr(const cv::Mat& image, int width, int height, const cv::Scalar& fill) {
  cv::Mat canvas;
  if (image.empty()) {
    canvas = cv::Mat(std::max(height, 1), std::max(width, 1), CV_8UC3, fill);
  } else if (image.channels() == 1) {
    cv::cvtColor(image, canvas, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, canvas, cv::COLOR_BGRA2BGR);
  } else {
    canvas = image.clone();
  }
  return canvas;
}

void PutLabel(cv::Mat* canvas, const std::string& text, cv::Point org, double scale, const cv::Scalar& colour) {
  const int thick = std::max(1, static_cast<int>(std::lround(scale * 1.5)));
  cv::putText(*canvas, text, org, cv::FONT_HERSHEY_SIMPLEX, 0.5 * scale, cv::Scalar(0, 0, 0), thick + 2, cv::LINE_AA);
  cv::putText(*canvas, text, org, cv::FONT_HERSHEY_SIMPLEX, 0.5 * scale, colour, thick, cv::LINE_AA);
}

}  // namespace

std::vector<RowMatrixX3d> PosedMeshes(const BodyModel& model, const std::vector<DrawnPerson>& people) {
  std::vector<RowMatrixX3d> out(people.size());
  for (size_t i = 0; i < people.size(); ++i)
    if (Fitted(people[i])) out[i] = PoseBody(model, people[i].result->params, /*with_mesh=*/true).vertices;
  return out;
}

cv::Mat RenderOverlay(const cv::Mat& image, const BodyModel& model, const std::vector<DrawnPerson>& people,
                      const OverlayOptions& options) {
  const PinholeCamera camera = people.empty() || people.front().input == nullptr ? PinholeCamera()
                                                                                 : people.front().input->camera;
  cv::Mat canvas = ToBgr(image, camera.width, camera.height, cv::Scalar(64, 64, 64));
  const int W = canvas.cols, H = canvas.rows;
  const std::vector<RowMatrixX3d> meshes = PosedMeshes(model, people);
  std::vector<RasterMesh> raster_meshes;
  std::vector<cv::Scalar> colours;
  for (size_t i = 0; i < people.size(); ++i) {
    colours.push_back(PersonColour(static_cast<int>(i)));
    if (meshes[i].rows() == 0) continue;
    raster_meshes.push_back({&meshes[i], &model.faces, ToUnitColour(colours.back()), static_cast<int>(i)});
  }
  // Marks and text scale with the image (1 at 640 px); the legend only where it fits.
  const double scale = std::max(0.5, std::max(W, H) / 640.0);
  if (!raster_meshes.empty()) {
    const Composited c = RenderAt(camera, W, H, raster_meshes, Factor(options, W, H), options.raster);
    Blend(c, static_cast<float>(std::clamp(options.mesh_opacity, 0.0, 1.0)), &canvas);
    if (options.outline && !c.roi.empty())
      DrawOutline(c.id, c.roi, std::max(1, static_cast<int>(std::lround(scale))), colours, &canvas);
  }

  const int thick = std::max(1, static_cast<int>(std::lround(scale)));
  const int radius = std::max(2, static_cast<int>(std::lround(3 * scale)));
  if (options.keypoints) {
    for (size_t p = 0; p < people.size(); ++p) {
      if (people[p].input == nullptr) continue;
      const FitInput& in = *people[p].input;
      const auto pt = [&](int i) { return cv::Point2d(in.keypoints(i, 0), in.keypoints(i, 1)); };
      for (int i = 0; i < kBody25NumPoints; ++i) {
        if (in.keypoints(i, 2) < options.min_confidence) continue;
        cv::circle(canvas, pt(i), radius + 1, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
        cv::circle(canvas, pt(i), radius, PersonColour(static_cast<int>(p)), cv::FILLED, cv::LINE_AA);
      }
      if (!Fitted(people[p])) continue;
      const FitResult& r = *people[p].result;
      for (int i = 0; i < kBody25NumPoints; ++i) {
        if (!r.used[i]) continue;
        const cv::Point2d q(r.projected(i, 0), r.projected(i, 1));
        cv::line(canvas, pt(i), q, cv::Scalar(0, 0, 255), thick, cv::LINE_AA);
        cv::circle(canvas, q, radius + thick, cv::Scalar(255, 255, 255), thick, cv::LINE_AA);
      }
    }
  }
  if (options.legend && std::min(W, H) >= 240) {
    int line = 0;
    const int step = static_cast<int>(std::lround(18 * scale));
    for (size_t p = 0; p < people.size(); ++p) {
      char text[128];
      if (Fitted(people[p]))
        std::snprintf(text, sizeof(text), "person %zu: %.1f px", p, people[p].result->mean_error_px);
      else
        std::snprintf(text, sizeof(text), "person %zu: not fitted", p);
      PutLabel(&canvas, text, cv::Point(static_cast<int>(8 * scale), step * ++line), scale, PersonColour(static_cast<int>(p)));
    }
    if (options.keypoints)
      PutLabel(&canvas, "dot: input, ring: model, red: residual", cv::Point(static_cast<int>(8 * scale), step * ++line),
               scale, cv::Scalar(255, 255, 255));
  }
  return canvas;
}

cv::Mat RenderSideView(const BodyModel& model, const std::vector<DrawnPerson>& people, const OverlayOptions& options) {
  const std::vector<RowMatrixX3d> meshes = PosedMeshes(model, people);
  PinholeCamera photo;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
  bool any = false;
  for (size_t i = 0; i < people.size(); ++i) {
    if (meshes[i].rows() == 0) continue;
    if (!any) photo = people[i].input->camera;
    any = true;
    lo = lo.cwiseMin(meshes[i].colwise().minCoeff().transpose());
    hi = hi.cwiseMax(meshes[i].colwise().maxCoeff().transpose());
  }
  if (!any) return cv::Mat();
  const int photo_w = std::max(photo.width, 1), photo_h = std::max(photo.height, 1);
  const double shrink = std::min(1.0, options.side_view_max_size / static_cast<double>(std::max(photo_w, photo_h)));
  const int W = std::max(1, static_cast<int>(std::lround(shrink * photo_w)));
  const int H = std::max(1, static_cast<int>(std::lround(shrink * photo_h)));
  photo.fx *= shrink;
  photo.fy *= shrink;

  // Side camera: rows of side_from_cam are (e_z, e_y, -e_x); eye at centre + D e_x. A point
  // with rel = p - centre has side coordinates (rel_z, rel_y, D - rel_x). D is the smallest
  // distance at which every vertex falls inside 90% of the frame.
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  PinholeCamera side = photo;
  side.fx = side.fy = std::max(photo.fx, photo.fy);
  side.cx = 0.5 * (W - 1);
  side.cy = 0.5 * (H - 1);
  double D = 0.0;
  for (const RowMatrixX3d& m : meshes)
    for (Eigen::Index v = 0; v < m.rows(); ++v) {
      const Eigen::Vector3d rel = m.row(v).transpose() - centre;
      D = std::max({D, rel.x() + 0.3, rel.x() + side.fx * std::abs(rel.z()) / (0.45 * W),
                    rel.x() + side.fy * std::abs(rel.y()) / (0.45 * H)});
    }
  Eigen::Matrix3d side_from_cam;
  side_from_cam << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  const Eigen::Vector3d eye = centre + D * Eigen::Vector3d::UnitX();
  std::vector<RowMatrixX3d> side_meshes(meshes.size());
  std::vector<RasterMesh> raster_meshes;
  for (size_t i = 0; i < meshes.size(); ++i) {
    if (meshes[i].rows() == 0) continue;
    side_meshes[i] = (meshes[i].rowwise() - eye.transpose()) * side_from_cam.transpose();
    raster_meshes.push_back({&side_meshes[i], &model.faces, ToUnitColour(PersonColour(static_cast<int>(i))),
                             static_cast<int>(i)});
  }

  // Background: vertical light-grey gradient.
  cv::Mat canvas(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y) canvas.row(y).setTo(cv::Scalar::all(235 - 35.0 * y / H));
  const double scale = std::max(0.5, std::max(W, H) / 640.0);

  // Depth axis: camera-frame z at the plane x = centre.x, where u = cx + f (z - centre_z) / D.
  const int axis_y = static_cast<int>(H - 24 * scale);
  const int thick = std::max(1, static_cast<int>(std::lround(scale)));
  cv::line(canvas, cv::Point(0, axis_y), cv::Point(W - 1, axis_y), cv::Scalar(90, 90, 90), thick, cv::LINE_AA);
  const double z_left = centre.z() - side.cx * D / side.fx, z_right = centre.z() + (W - 1 - side.cx) * D / side.fx;
  // Tick spacing: the first of 0.25, 0.5, 1, 2, 5, 10, 20, 50, ... m that leaves 70 px (at
  // 640 px) between labels. Ticks are counted by an integer index and capped, so any depth range
  // (a tiny focal length or a huge translation can make it 1e15 m, where z += step would no
  // longer change z) draws a bounded number of ticks; a non-finite range draws none.
  const double px_per_m = side.fx / D;
  const double min_step = 70.0 * scale / px_per_m;
  double step = 0.25;
  for (double s : {0.25, 0.5}) {
    step = s;
    if (s >= min_step) break;
  }
  if (step < min_step) {
    const double decade = std::pow(10.0, std::floor(std::log10(min_step)));
    for (double m : {1.0, 2.0, 5.0, 10.0}) {
      step = m * decade;
      if (step >= min_step) break;
    }
  }
  const double first = std::ceil(z_left / step), last = std::floor(z_right / step);
  constexpr double kMaxTicks = 100.0;  // W / 70 px at most, whatever the camera
  if (std::isfinite(first) && std::isfinite(last) && std::isfinite(step) && step > 0 && last - first < kMaxTicks) {
    for (double k = first; k <= last; k += 1.0) {
      double z = k * step;
      if (std::abs(z) < 1e-9) z = 0.0;  // no "-0 m"
      const double u_px = side.cx + side.fx * (z - centre.z()) / D;
      if (!(u_px > -1e6 && u_px < 1e6)) continue;
      const int u = static_cast<int>(std::lround(u_px));
      cv::line(canvas, cv::Point(u, axis_y - static_cast<int>(5 * scale)),
               cv::Point(u, axis_y + static_cast<int>(5 * scale)), cv::Scalar(90, 90, 90), thick, cv::LINE_AA);
      char text[32];
      std::snprintf(text, sizeof(text), "%g m", z);
      cv::putText(canvas, text, cv::Point(u + 3, axis_y + static_cast<int>(17 * scale)), cv::FONT_HERSHEY_SIMPLEX,
                  0.4 * scale, cv::Scalar(60, 60, 60), thick, cv::LINE_AA);
    }
  }

  Blend(RenderAt(side, W, H, raster_meshes, Factor(options, W, H), options.raster), 1.0f, &canvas);
  if (std::min(W, H) >= 240)
    PutLabel(&canvas, "side view: photo camera to the left, depth to the right",
             cv::Point(static_cast<int>(8 * scale), static_cast<int>(18 * scale)), scale, cv::Scalar(255, 255, 255));
  return canvas;
}

}  // namespace bodyfit
