// SPDX-License-Identifier: MIT
// Image headers and the pixel budget: sizes read from each supported header match what OpenCV
// decodes, and a tiny file that declares a huge image is refused before it is decoded.
#include "bodyfit/render/image_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "bodyfit/core/error.h"

namespace bodyfit {
namespace {

std::string TempDir() {
  char tmpl[] = "/tmp/bodyfit_image_io_test_XXXXXX";
  return mkdtemp(tmpl);
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string Be32(uint32_t v) {
  return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                     static_cast<char>(v)};
}

// A PNG signature and an IHDR chunk declaring w x h RGB, followed by a junk IDAT: a few dozen
// bytes that would decode to w * h * 3 bytes.
std::string DeclaredPng(uint32_t w, uint32_t h) {
  return std::string("\x89PNG\r\n\x1a\n", 8) + Be32(13) + "IHDR" + Be32(w) + Be32(h) + std::string("\x08\x02\0\0\0", 5) +
         Be32(0) /*crc*/ + Be32(4) + "IDAT" + "junk" + Be32(0);
}

TEST(ImageIoTest, HeaderSizesMatchTheDecodedImageInEveryFormat) {
  const std::string dir = TempDir();
  const cv::Mat image(37, 53, CV_8UC3, cv::Scalar(10, 200, 30));
  for (const char* ext : {"png", "jpg", "bmp", "tiff", "webp", "ppm"}) {
    const std::string path = dir + "/x." + ext;
    if (!cv::imwrite(path, image)) {
      ADD_FAILURE() << "OpenCV cannot write ." << ext;
      continue;
    }
    const std::optional<ImageHeader> h = ReadImageHeader(path);
    ASSERT_TRUE(h.has_value()) << ext;
    EXPECT_EQ(h->width, 53) << ext;
    EXPECT_EQ(h->height, 37) << ext;
    const cv::Mat back = ReadImageWithinBudget(path, 53 * 37);
    EXPECT_EQ(back.cols, 53) << ext;
    EXPECT_EQ(back.rows, 37) << ext;
    EXPECT_THROW(ReadImageWithinBudget(path, 53 * 37 - 1), Error) << ext;
  }
  std::filesystem::remove_all(dir);
}

TEST(ImageIoTest, DeclaredHugePngIsRefusedBeforeDecoding) {
  const std::string dir = TempDir();
  const std::string path = dir + "/huge.png";
  WriteBytes(path, DeclaredPng(100000, 100000));  // 10 GP, 30 GB if decoded
  const std::optional<ImageHeader> h = ReadImageHeader(path);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->format, "png");
  EXPECT_EQ(h->width, 100000);
  EXPECT_EQ(h->height, 100000);
  try {
    ReadImageWithinBudget(path, kDefaultMaxImagePixels);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("huge.png: 100000 x 100000 px (10000 MP) is over the limit of 100 MP"),
              std::string::npos)
        << e.what();
  }
  // One side alone over the budget (its product would fit in 64 bits but not in the budget).
  WriteBytes(path, DeclaredPng(0x7fffffff, 1));
  EXPECT_THROW(ReadImageWithinBudget(path, kDefaultMaxImagePixels), Error);
  std::filesystem::remove_all(dir);
}

TEST(ImageIoTest, DeclaredHugeBmpAndPnmAreRefused) {
  const std::string dir = TempDir();
  std::string bmp = "BM" + std::string(12, '\0') + std::string("\x28\0\0\0", 4) + std::string("\x40\x42\x0f\0", 4) +
                    std::string("\xc0\xbd\xf0\xff", 4) + std::string(40, '\0');  // 1000000 x -1000000 (top-down)
  WriteBytes(dir + "/huge.bmp", bmp);
  const std::optional<ImageHeader> b = ReadImageHeader(dir + "/huge.bmp");
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->width, 1000000);
  EXPECT_EQ(b->height, 1000000);
  EXPECT_THROW(ReadImageWithinBudget(dir + "/huge.bmp", kDefaultMaxImagePixels), Error);
  WriteBytes(dir + "/huge.ppm", "P6\n# comment\n200000 300000\n255\n\x01\x02\x03");
  const std::optional<ImageHeader> p = ReadImageHeader(dir + "/huge.ppm");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->width, 200000);
  EXPECT_EQ(p->height, 300000);
  EXPECT_THROW(ReadImageWithinBudget(dir + "/huge.ppm", kDefaultMaxImagePixels), Error);
  std::filesystem::remove_all(dir);
}

TEST(ImageIoTest, UnknownOrTruncatedHeadersAreErrorsNotCrashes) {
  const std::string dir = TempDir();
  for (const std::string& bytes : {std::string("not an image"), std::string(""), std::string("\x89PNG\r\n\x1a\n", 8),
                                   std::string("\xff\xd8\xff\xe0\0\x10JFIF", 10), std::string("II*\0\x08\0\0\0", 8),
                                   std::string("RIFF\x10\0\0\0WEBPVP8 ", 16), std::string("P6\n12")}) {
    WriteBytes(dir + "/bad", bytes);
    EXPECT_FALSE(ReadImageHeader(dir + "/bad").has_value()) << bytes.size() << " bytes";
    try {
      ReadImageWithinBudget(dir + "/bad", kDefaultMaxImagePixels);
      ADD_FAILURE() << "expected an error for " << bytes.size() << " bytes";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("bad: cannot decode image"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ReadImageHeader(dir + "/missing.png"), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bodyfit
