// SPDX-License-Identifier: MIT
// What people look at: the fitted bodies rendered over the photo (semi-transparent, shaded,
// z-buffered, one colour per person, outlined), with the input keypoints, the reprojected model
// points and the residual between them; and a side view of the same bodies.
// Person i has PersonColour(i) (debug_drawing.h), as in <stem>_keypoints.png.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "bodyfit/model/body_model.h"
#include "bodyfit/render/debug_drawing.h"
#include "bodyfit/render/rasterizer.h"

namespace bodyfit {

struct OverlayOptions {
  // Opacity of the body over the photo: 0.6 keeps the photo readable through it.
  double mesh_opacity = 0.6;
  // Draw the silhouette outline opaque in the person's colour (shows the fit's edge clearly).
  bool outline = true;
  // Draw input keypoints (filled dots), reprojected model points (white rings) and residuals
  // (red lines), over the mesh.
  bool keypoints = true;
  // Keypoints below this confidence are not drawn (the fit's own threshold by default).
  double min_confidence = 0.1;
  // Supersampling per axis for smooth edges; images over 2000 px on a side use 1.
  int supersample = 2;
  // Legend (one line per person with the mean error) in the top-left corner.
  bool legend = true;
  // Longest side of the side view in pixels (smaller photos keep their size).
  int side_view_max_size = 2000;
  RasterOptions raster;
};

// The photo (BGR or grey; a grey canvas of the first person's camera size when empty) with the
// fitted people drawn over it. People without an ok result get only their keypoints.
// Returns an image of the photo's size. Camera: each person's FitInput::camera (they share one).
cv::Mat RenderOverlay(const cv::Mat& image, const BodyModel& model, const std::vector<DrawnPerson>& people,
                      const OverlayOptions& options = {});

// A side view of all fitted people: a virtual camera with the photo camera's focal length,
// looking along the photo camera's -x axis (from the image's right-hand side) at the bodies'
// centre, placed so that every body fits. The photo camera is off to the left; image right is
// depth (camera-frame +z), with a depth axis in metres along the bottom. Opaque shading, grey
// background, the photo's size and aspect, at most OverlayOptions::side_view_max_size pixels on
// its longer side (a diagnostic view needs no 24 MP). Empty image if nobody was fitted.
cv::Mat RenderSideView(const BodyModel& model, const std::vector<DrawnPerson>& people,
                       const OverlayOptions& options = {});

// The fitted posed meshes of the people with ok results, camera frame (index as in `people`;
// empty matrix for people without a result).
std::vector<RowMatrixX3d> PosedMeshes(const BodyModel& model, const std::vector<DrawnPerson>& people);

}  // namespace bodyfit
