// SPDX-License-Identifier: MIT
// `bodyfit view` end to end: the page of a fit of the bundled sample, opened in headless Chromium
// (Debian's `chromium`; skipped where it is missing), whose mask mode (#mask: the meshes flat white
// on black through the photo camera) must cover the pixels that bodyfit's own rasteriser
// (render/rasterizer.h, which draws the overlay) covers; and the bad-input matrix: one error line
// naming the file, exit 1, no page.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "bodyfit/io/params_json.h"
#include "bodyfit/model/body_model_io.h"
#include "bodyfit/model/lbs.h"
#include "bodyfit/render/image_io.h"
#include "bodyfit/render/rasterizer.h"
#include "testing/assets.h"
#include "testing/run_command.h"

namespace bodyfit {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::CountLines;
using testing::MakeTempDir;
using testing::RunBodyfit;
using testing::Slurp;

const std::string kImage = BODYFIT_ASSETS_DIR "/samples/000000000785.jpg";
const std::string kKeypoints = BODYFIT_ASSETS_DIR "/samples/000000000785_keypoints.json";
const std::string kStem = "000000000785";

// Measured on the sample (README "Viewer"; printed by this test): the page's mask against the
// rasteriser's silhouette (about 17,400 of 640 x 425 pixels) has IoU 0.9987; with the principal
// point 0.5 px off (#mask&shift=0.5) about 0.97, 32 px off (#mask-shifted) 0.17. So 0.98 fails a
// camera half a pixel off and leaves 0.019 (about 330 boundary pixels) for the differences
// between the two rasterisers.
constexpr double kMinIoU = 0.98;

// Chromium's command, or "" where it is not installed ($BODYFIT_CHROMIUM overrides).
std::string Chromium() {
  if (const char* env = std::getenv("BODYFIT_CHROMIUM"); env != nullptr && *env != '\0') return env;
  return std::system("command -v chromium >/dev/null 2>&1") == 0 ? "chromium" : "";
}

// A screenshot of `url` at width x height CSS pixels (device scale 1) into `png`. Headless
// Chromium with WebGL on the CPU (SwiftShader through ANGLE); --virtual-time-budget lets the
// page's scripts (the .glb parsing is asynchronous) finish before the picture is taken.
void Screenshot(const std::string& chromium, const std::string& url, int width, int height, const std::string& png,
                const std::string& work_dir) {
  const std::string cmd = "timeout 120 '" + chromium + "' --headless --no-sandbox --use-angle=swiftshader " +
                          "--enable-unsafe-swiftshader --hide-scrollbars --force-device-scale-factor=1 " +
                          "--no-first-run --user-data-dir='" + work_dir + "/chromium-profile' --window-size=" +
                          std::to_string(width) + "," + std::to_string(height) + " --virtual-time-budget=20000 " +
                          "--screenshot='" + png + "' '" + url + "' >'" + work_dir + "/chromium.log' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << Slurp(work_dir + "/chromium.log");
  ASSERT_TRUE(fs::exists(png)) << Slurp(work_dir + "/chromium.log");
}

// Intersection over union of two masks (non-zero = covered).
double IoU(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat both, either;
  cv::bitwise_and(a, b, both);
  cv::bitwise_or(a, b, either);
  const int n = cv::countNonZero(either);
  return n == 0 ? 0.0 : static_cast<double>(cv::countNonZero(both)) / n;
}

// The mesh pixels of a screenshot: the mask page draws the meshes white on black.
cv::Mat ScreenshotMask(const std::string& png) {
  const cv::Mat image = ReadImageWithinBudget(png, kDefaultMaxImagePixels);
  cv::Mat mask(image.rows, image.cols, CV_8U);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b bgr = image.at<cv::Vec3b>(y, x);
      mask.at<uint8_t>(y, x) = bgr[0] + bgr[1] + bgr[2] > 3 * 127 ? 255 : 0;
    }
  return mask;
}

// The silhouette of the fit in `json_path` as bodyfit's rasteriser draws it for the overlay.
cv::Mat RasterMask(const std::string& json_path, int* width, int* height) {
  const nlohmann::json j = nlohmann::json::parse(Slurp(json_path));
  PinholeCamera camera;
  camera.fx = j["camera"]["fx"];
  camera.fy = j["camera"]["fy"];
  camera.cx = j["camera"]["cx"];
  camera.cy = j["camera"]["cy"];
  *width = camera.width = j["camera"]["width"];
  *height = camera.height = j["camera"]["height"];
  const BodyModel model = LoadBodyModel(testing::SourceAssets().body_model);
  const PosedBody body = PoseBody(model, BodyParamsFromJson(j, json_path), /*with_mesh=*/true);
  RasterMesh mesh;
  mesh.vertices_in_cam = &body.vertices;
  mesh.faces = &model.faces;
  const Raster raster = RasterizeMeshes(camera, camera.width, camera.height, {mesh});
  cv::Mat mask = raster.id >= 0;  // 255 where covered
  return mask;
}

// One fit of the sample for the whole suite (with and without .glb files).
class ViewCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(MakeTempDir("bodyfit_view"));
    const std::string fit = "fit --image " + kImage + " --keypoints " + kKeypoints + " --quiet --out ";
    fit_ok_ = RunBodyfit(fit + *dir_ + "/fit").exit_code == 0 &&
              RunBodyfit(fit + *dir_ + "/fit_no_glb --no-gltf").exit_code == 0;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  void SetUp() override { ASSERT_TRUE(fit_ok_) << "bodyfit fit failed on the sample"; }

  // A copy of the fit folder to break, without a page.
  static std::string CopyOfFit(const std::string& name) {
    const std::string copy = *dir_ + "/" + name;
    fs::remove_all(copy);
    fs::copy(*dir_ + "/fit", copy);
    fs::remove(copy + "/view.html");  // the page of another test
    return copy;
  }

  // `bodyfit view ARGS` must fail with exit 1, one line that names `names`, and leave no page
  // (nor a temporary file) in `folder`.
  static void ExpectViewFails(const std::string& args, const std::string& names, const std::string& folder) {
    const auto r = RunBodyfit("view " + args);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(CountLines(r.err), 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("bodyfit: error: " + names));
    EXPECT_EQ(r.out, "");
    if (!fs::is_directory(folder)) return;
    for (const auto& e : fs::directory_iterator(folder)) {
      EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr("view.html"))) << e.path();
    }
  }

  static std::string* dir_;
  static bool fit_ok_;
};
std::string* ViewCliTest::dir_ = nullptr;
bool ViewCliTest::fit_ok_ = false;

#ifdef BODYFIT_HAVE_THREEJS

TEST_F(ViewCliTest, WritesOneSelfContainedPage) {
  const std::string page = *dir_ + "/fit/view.html";
  const auto r = RunBodyfit("view " + *dir_ + "/fit");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("1 photo(s), 1 people -> " + page));
  const std::string html = Slurp(page);
  EXPECT_THAT(html, HasSubstr("REVISION=\"111\""));        // three.js from libjs-three
  EXPECT_THAT(html, HasSubstr("GLTFLoader"));
  EXPECT_THAT(html, HasSubstr("OrbitControls"));
  EXPECT_THAT(html, HasSubstr("data:image/jpeg;base64,/9j/"));  // the photo (JPEG starts FF D8 FF)
  EXPECT_THAT(html, HasSubstr("\"glb\":\"Z2xURg"));         // the .glb ("glTF")
  EXPECT_THAT(html, HasSubstr("2D error (px)"));
  // Nothing is loaded from elsewhere: no script or image source, no URL scheme but data:.
  EXPECT_THAT(html, ::testing::Not(HasSubstr("<script src")));
  EXPECT_THAT(html, ::testing::Not(HasSubstr("src=\"http")));
  const auto other = RunBodyfit("view " + *dir_ + "/fit --quiet --out " + *dir_ + "/elsewhere.html");
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_EQ(other.out, "");
  EXPECT_EQ(Slurp(*dir_ + "/elsewhere.html"), html);
}

// One photo per stem, people in the order of their index; a person without .glb is posed from
// its parameter file.
TEST_F(ViewCliTest, ShowsEachPhotoOfAFolder) {
  const std::string two = CopyOfFit("two");
  fs::copy_file(two + "/" + kStem + "_0.json", two + "/other_0.json");
  fs::copy_file(two + "/" + kStem + "_0.glb", two + "/other_0.glb");
  fs::copy_file(two + "/" + kStem + "_0.json", two + "/" + kStem + "_12.json");  // no .glb
  fs::copy_file(two + "/" + kStem + "_0.json", two + "/" + kStem + "_3.json");
  fs::copy_file(two + "/" + kStem + "_0.glb", two + "/" + kStem + "_3.glb");
  const auto r = RunBodyfit("view " + two);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("2 photo(s), 4 people"));
  const std::string html = Slurp(two + "/view.html");
  const size_t first = html.find("\"name\":\"" + kStem + "\"");
  const size_t second = html.find("\"name\":\"other\"");
  ASSERT_NE(first, std::string::npos);
  ASSERT_NE(second, std::string::npos);
  EXPECT_LT(first, second);  // sorted by stem
  const size_t p0 = html.find("\"label\":\"person 0\""), p3 = html.find("\"label\":\"person 3\"");
  const size_t p12 = html.find("\"label\":\"person 12\"");
  EXPECT_LT(p0, p3);
  EXPECT_LT(p3, p12);
  EXPECT_LT(p12, second);
}

// The page's mask through the photo camera against bodyfit's rasteriser, for the .glb that
// `bodyfit fit` wrote and for the one the viewer poses from the parameters (--no-gltf); and the
// deliberately wrong camera (#mask-shifted) must fail the same threshold.
TEST_F(ViewCliTest, MaskScreenshotLinesUpWithTheRenderer) {
  const std::string chromium = Chromium();
  if (chromium.empty()) GTEST_SKIP() << "Debian's chromium is not installed (apt install chromium)";
  for (const std::string folder : {"fit", "fit_no_glb"}) {
    SCOPED_TRACE(folder);
    const std::string fit_dir = *dir_ + "/" + folder;
    const auto r = RunBodyfit("view " + fit_dir + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    int width = 0, height = 0;
    const cv::Mat expected = RasterMask(fit_dir + "/" + kStem + "_0.json", &width, &height);
    ASSERT_GT(cv::countNonZero(expected), 5000);
    const std::string url = "file://" + fit_dir + "/view.html";
    Screenshot(chromium, url + "#mask", width, height, *dir_ + "/mask.png", *dir_);
    Screenshot(chromium, url + "#mask-shifted", width, height, *dir_ + "/shifted.png", *dir_);
    Screenshot(chromium, url + "#mask&shift=0.5", width, height, *dir_ + "/half.png", *dir_);
    const cv::Mat mask = ScreenshotMask(*dir_ + "/mask.png");
    ASSERT_EQ(mask.cols, width);
    ASSERT_EQ(mask.rows, height);
    const double iou = IoU(mask, expected);
    const double iou_shifted = IoU(ScreenshotMask(*dir_ + "/shifted.png"), expected);
    const double iou_half = IoU(ScreenshotMask(*dir_ + "/half.png"), expected);
    std::printf("%s: %d mesh pixels; IoU with the rasteriser %.4f, principal point 0.5 px off %.4f, 32 px off %.4f\n",
                folder.c_str(), cv::countNonZero(expected), iou, iou_half, iou_shifted);
    EXPECT_GT(iou, kMinIoU);
    EXPECT_LT(iou_shifted, kMinIoU);
    EXPECT_LT(iou_half, kMinIoU);
  }
}

TEST_F(ViewCliTest, BadInputGivesOneLineNamingTheFileAndNoPage) {
  ExpectViewFails(*dir_ + "/no_such_folder", *dir_ + "/no_such_folder: no such folder", *dir_);
  const std::string empty = *dir_ + "/empty";
  fs::create_directories(empty);
  std::ofstream(empty + "/notes_1.json") << "{\"people\": []}\n";  // valid JSON, not a fit: skipped
  ExpectViewFails(empty, empty + ": no fits in this folder", empty);

  const std::string bad_json = CopyOfFit("bad_json");
  std::ofstream(bad_json + "/" + kStem + "_0.json") << "{\"schema\": \"bodyfit-fit\",";
  ExpectViewFails(bad_json, bad_json + "/" + kStem + "_0.json: not valid JSON", bad_json);

  const std::string no_camera = CopyOfFit("no_camera");
  nlohmann::json fit = nlohmann::json::parse(Slurp(no_camera + "/" + kStem + "_0.json"));
  fit["camera"].erase("fx");
  std::ofstream(no_camera + "/" + kStem + "_0.json") << fit.dump();
  ExpectViewFails(no_camera, no_camera + "/" + kStem + "_0.json: camera.fx is missing", no_camera);

  const std::string bad_glb = CopyOfFit("bad_glb");
  fs::resize_file(bad_glb + "/" + kStem + "_0.glb", 1000);
  ExpectViewFails(bad_glb, bad_glb + "/" + kStem + "_0.glb: not a valid glTF binary", bad_glb);

  // The photo: not where the fit says, and another photo of the same name.
  const std::string moved = CopyOfFit("moved");
  fit = nlohmann::json::parse(Slurp(moved + "/" + kStem + "_0.json"));
  fit["image"]["path"] = *dir_ + "/gone/" + kStem + ".jpg";
  std::ofstream(moved + "/" + kStem + "_0.json") << fit.dump();
  ExpectViewFails(moved, *dir_ + "/gone/" + kStem + ".jpg: the photo of", moved);
  const std::string photos = *dir_ + "/photos";
  fs::create_directories(photos);
  WritePng(photos + "/" + kStem + ".jpg", cv::Mat(20, 30, CV_8UC3, cv::Scalar(0, 0, 0)));  // another size
  ExpectViewFails(moved + " --images " + photos, photos + "/" + kStem + ".jpg: the photo is", moved);
  EXPECT_EQ(RunBodyfit("view " + moved + " --quiet --images " + fs::path(kImage).parent_path().string()).exit_code, 0);
}

#else  // no three.js when the build was configured

TEST_F(ViewCliTest, SaysWhichPackageIsMissing) {
  const auto r = RunBodyfit("view " + *dir_ + "/fit");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("libjs-three"));
  EXPECT_FALSE(fs::exists(*dir_ + "/fit/view.html"));
}

#endif

}  // namespace
}  // namespace bodyfit
