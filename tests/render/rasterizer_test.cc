// SPDX-License-Identifier: MIT
// The software rasteriser on hand-checkable scenes: coverage and pixel-centre convention,
// perspective-correct depth, the z-buffer between meshes in either order, shading bounds.
#include "bodyfit/render/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bodyfit {
namespace {

PinholeCamera Camera(int w, int h, double f) {
  PinholeCamera c;
  c.fx = c.fy = f;
  c.cx = 0.5 * (w - 1);
  c.cy = 0.5 * (h - 1);
  c.width = w;
  c.height = h;
  return c;
}

// Axis-aligned square [x0, x1] x [y0, y1] at depth z as two triangles.
void Square(double x0, double y0, double x1, double y1, double z, RowMatrixX3d* v, RowMatrixX3i* f) {
  v->resize(4, 3);
  *v << x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z;
  f->resize(2, 3);
  *f << 0, 1, 2, 0, 2, 3;
}

TEST(RasterizerTest, SquareCoversExactlyThePixelCentresInside) {
  // f = 100, z = 1: the square [-0.1, 0.1]^2 spans u in [cx - 10, cx + 10] = [9.5, 29.5] in a 40 px
  // image (cx = 19.5): centres 10..29, i.e. 20 x 20 pixels.
  const PinholeCamera cam = Camera(40, 40, 100.0);
  RowMatrixX3d v;
  RowMatrixX3i f;
  Square(-0.1, -0.1, 0.1, 0.1, 1.0, &v, &f);
  const Raster r = RasterizeMeshes(cam, 40, 40, {{&v, &f, {1, 1, 1}, 7}});
  EXPECT_EQ(cv::countNonZero(r.id == 7), 400);
  EXPECT_EQ(r.id.at<int>(10, 10), 7);
  EXPECT_EQ(r.id.at<int>(29, 29), 7);
  EXPECT_EQ(r.id.at<int>(9, 10), -1);
  EXPECT_EQ(r.id.at<int>(30, 30), -1);
  EXPECT_FLOAT_EQ(r.depth.at<float>(20, 20), 1.0f);
  EXPECT_TRUE(std::isinf(r.depth.at<float>(0, 0)));
  // Facing the camera, lit by the headlight: bright, within [ambient, 1].
  const cv::Vec3f c = r.colour.at<cv::Vec3f>(20, 20);
  EXPECT_GT(c[0], 0.5f);
  EXPECT_LE(c[0], 1.0f);
}

TEST(RasterizerTest, DepthIsPerspectiveCorrectOnATiltedPlane) {
  // Plane z = 2 + 0.5 x, seen through a 64 px camera with f = 50. For the pixel ray
  // d = ((u - cx) / f, (v - cy) / f, 1): z = 2 / (1 - 0.5 (u - cx) / f).
  const PinholeCamera cam = Camera(64, 64, 50.0);
  RowMatrixX3d v(4, 3);
  v << -1.5, -1.5, 2 - 0.75, 1.5, -1.5, 2 + 0.75, 1.5, 1.5, 2 + 0.75, -1.5, 1.5, 2 - 0.75;
  RowMatrixX3i f(2, 3);
  f << 0, 1, 2, 0, 2, 3;
  const Raster r = RasterizeMeshes(cam, 64, 64, {{&v, &f, {1, 1, 1}, 0}});
  for (int u : {5, 20, 32, 50, 55}) {
    const double expected = 2.0 / (1.0 - 0.5 * (u - cam.cx) / cam.fx);
    EXPECT_NEAR(r.depth.at<float>(32, u), expected, 1e-5) << "u = " << u;
  }
}

TEST(RasterizerTest, NearerMeshWinsInEitherOrder) {
  const PinholeCamera cam = Camera(32, 32, 40.0);
  RowMatrixX3d near_v, far_v;
  RowMatrixX3i near_f, far_f;
  Square(-0.2, -0.2, 0.2, 0.2, 1.0, &near_v, &near_f);
  Square(-1.0, -1.0, 1.0, 1.0, 3.0, &far_v, &far_f);
  const RasterMesh near_mesh{&near_v, &near_f, {1, 0, 0}, 1}, far_mesh{&far_v, &far_f, {0, 1, 0}, 2};
  for (const auto& order : {std::vector<RasterMesh>{near_mesh, far_mesh}, std::vector<RasterMesh>{far_mesh, near_mesh}}) {
    const Raster r = RasterizeMeshes(cam, 32, 32, order);
    EXPECT_EQ(r.id.at<int>(16, 16), 1);
    EXPECT_FLOAT_EQ(r.depth.at<float>(16, 16), 1.0f);
    EXPECT_EQ(r.id.at<int>(4, 4), 2);
    const cv::Vec3f c = r.colour.at<cv::Vec3f>(16, 16);  // the front mesh's colour (B, G, R) = (1, 0, 0)
    EXPECT_GT(c[0], 3 * c[1]);
  }
}

TEST(RasterizerTest, TrianglesBehindTheCameraAreNotDrawn) {
  const PinholeCamera cam = Camera(16, 16, 20.0);
  RowMatrixX3d v;
  RowMatrixX3i f;
  Square(-1, -1, 1, 1, -1.0, &v, &f);
  const Raster r = RasterizeMeshes(cam, 16, 16, {{&v, &f, {1, 1, 1}, 0}});
  EXPECT_EQ(cv::countNonZero(r.id >= 0), 0);
}

TEST(RasterizerTest, ScaledCameraKeepsPixelCentres) {
  const PinholeCamera cam = Camera(40, 30, 100.0);
  const PinholeCamera s = ScaledCamera(cam, 2);
  // A point that projects to pixel (u, v) projects to 2 (u + 0.5) - 0.5 in the scaled camera.
  const double p[3] = {0.3, -0.2, 2.0};
  double a[2], b[2];
  ASSERT_TRUE(Project(cam, p, a));
  ASSERT_TRUE(Project(s, p, b));
  EXPECT_NEAR(b[0], 2 * (a[0] + 0.5) - 0.5, 1e-12);
  EXPECT_NEAR(b[1], 2 * (a[1] + 0.5) - 0.5, 1e-12);
  EXPECT_EQ(s.width, 80);
}

TEST(RasterizerTest, TrianglesCrossingTheNearPlaneAreClipped) {
  // A floor-like square from z = -1 (behind) to z = 3 at y = 0.5: only z >= near is drawn, and
  // the depth on the image row of a point in front equals the exact ray-plane intersection.
  const PinholeCamera cam = Camera(64, 64, 40.0);
  RowMatrixX3d v(4, 3);
  v << -1, 0.5, -1, 1, 0.5, -1, 1, 0.5, 3, -1, 0.5, 3;
  RowMatrixX3i f(2, 3);
  f << 0, 1, 2, 0, 2, 3;
  RasterOptions o;
  o.near_m = 0.1;
  const Raster r = RasterizeMeshes(cam, 64, 64, {{&v, &f, {1, 1, 1}, 0}}, o);
  // Row v: ray y / z = (v - cy) / f, so z = 0.5 f / (v - cy).
  for (int row : {40, 50, 63}) {
    const double z = 0.5 * cam.fy / (row - cam.cy);
    EXPECT_NEAR(r.depth.at<float>(row, 32), z, 1e-5) << "row " << row;
  }
  EXPECT_EQ(r.id.at<int>(20, 32), -1);  // above the horizon: nothing
  double min_depth = 1e9;
  cv::minMaxLoc(r.depth, &min_depth);
  EXPECT_GE(min_depth, o.near_m - 1e-6);
}

// A camera inside the body makes every triangle cover the frame: the work is capped at
// max_tests_per_pixel per pixel and the rest skipped, instead of triangles x pixels tests.
TEST(RasterizerTest, WorkIsCappedWhenEveryTriangleCoversTheFrame) {
  const PinholeCamera cam = Camera(200, 200, 100.0);
  const int n = 2000;  // full-frame squares at z = 1..2: 2000 x 40000 = 8e7 tests uncapped
  RowMatrixX3d v(4 * n, 3);
  RowMatrixX3i f(2 * n, 3);
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 + k * 0.0005;
    v.block(4 * k, 0, 4, 3) << -5, -5, z, 5, -5, z, 5, 5, z, -5, 5, z;
    f.block(2 * k, 0, 2, 3) << 4 * k, 4 * k + 1, 4 * k + 2, 4 * k, 4 * k + 2, 4 * k + 3;
  }
  RasterOptions capped;
  capped.max_tests_per_pixel = 16.0;  // 8 squares' worth
  const Raster r = RasterizeMeshes(cam, 200, 200, {{&v, &f, {1, 1, 1}, 3}}, capped);
  EXPECT_TRUE(r.truncated);
  // The first squares were drawn: the nearest one (z = 1) is in front everywhere.
  EXPECT_EQ(cv::countNonZero(r.id == 3), 200 * 200);
  EXPECT_FLOAT_EQ(r.depth.at<float>(100, 100), 1.0f);
  // The default cap does not touch a normal scene.
  RowMatrixX3d sv;
  RowMatrixX3i sf;
  Square(-0.1, -0.1, 0.1, 0.1, 1.0, &sv, &sf);
  EXPECT_FALSE(RasterizeMeshes(cam, 200, 200, {{&sv, &sf, {1, 1, 1}, 0}}).truncated);
}

// Projections at 1e300 or from a zero focal length are skipped, not drawn over everything.
TEST(RasterizerTest, NonFiniteProjectionsDrawNothing) {
  RowMatrixX3d v;
  RowMatrixX3i f;
  Square(-1e300, -1e300, 1e300, 1e300, 1.0, &v, &f);  // u = f x / z overflows to +-inf
  const Raster r = RasterizeMeshes(Camera(50, 50, 1e300), 50, 50, {{&v, &f, {1, 1, 1}, 1}});
  EXPECT_EQ(cv::countNonZero(r.id >= 0), 0);
}

}  // namespace
}  // namespace bodyfit
