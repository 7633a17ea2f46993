// SPDX-License-Identifier: MIT
#include "bodyfit/render/image_io.h"

// clang-format off
#include <cstdio>
#include <jpeglib.h>
// clang-format on
#include <setjmp.h>
#include <tiffio.h>
#include <webp/decode.h>

#include <cctype>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "bodyfit/core/error.h"

namespace bodyfit {
namespace {

uint32_t Be32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
uint32_t Le32(const unsigned char* p) {
  return (uint32_t{p[3]} << 24) | (uint32_t{p[2]} << 16) | (uint32_t{p[1]} << 8) | uint32_t{p[0]};
}
uint16_t Le16(const unsigned char* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }

// libjpeg reports errors through error_exit, which must not return: jump back out.
struct JpegError {
  jpeg_error_mgr manager;
  jmp_buf jump;
};
void JpegErrorExit(j_common_ptr cinfo) { longjmp(reinterpret_cast<JpegError*>(cinfo->err)->jump, 1); }
void JpegSilent(j_common_ptr, int) {}

// Only plain C objects live in this frame (longjmp skips destructors).
bool JpegSize(const char* path, int64_t* width, int64_t* height) {
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) return false;
  jpeg_decompress_struct cinfo;
  JpegError error;
  cinfo.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = JpegErrorExit;
  error.manager.emit_message = JpegSilent;
  if (setjmp(error.jump)) {
    jpeg_destroy_decompress(&cinfo);
    std::fclose(f);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_stdio_src(&cinfo, f);
  const bool ok = jpeg_read_header(&cinfo, TRUE) == JPEG_HEADER_OK;
  *width = cinfo.image_width;
  *height = cinfo.image_height;
  jpeg_destroy_decompress(&cinfo);
  std::fclose(f);
  return ok;
}

bool TiffSize(const std::string& path, int64_t* width, int64_t* height) {
  TIFFSetErrorHandler(nullptr);  // no libtiff chatter on stderr; a bad header reads as "corrupt"
  TIFFSetWarningHandler(nullptr);
  TIFF* tif = TIFFOpen(path.c_str(), "rm");  // m: no memory-mapping
  if (tif == nullptr) return false;
  uint32_t w = 0, h = 0;
  const bool ok = TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w) == 1 && TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h) == 1;
  TIFFClose(tif);
  *width = w;
  *height = h;
  return ok;
}

// PNM (P1..P6): magic, then width and height as decimal text, '#' comments allowed.
bool PnmSize(const std::vector<unsigned char>& b, int64_t* width, int64_t* height) {
  size_t i = 2;
  int64_t values[2] = {0, 0};
  for (int64_t& v : values) {
    while (i < b.size() && (std::isspace(b[i]) || b[i] == '#')) {
      if (b[i] == '#')
        while (i < b.size() && b[i] != '\n') ++i;
      else
        ++i;
    }
    if (i >= b.size() || !std::isdigit(b[i])) return false;
    for (; i < b.size() && std::isdigit(b[i]) && v < (int64_t{1} << 40); ++i) v = 10 * v + (b[i] - '0');
  }
  *width = values[0];
  *height = values[1];
  return true;
}

}  // namespace

std::optional<ImageHeader> ReadImageHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  BODYFIT_CHECK(in.good()) << path << ": cannot open image";
  std::vector<unsigned char> b(64 * 1024);
  in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
  b.resize(static_cast<size_t>(in.gcount()));
  ImageHeader h;
  const auto starts = [&](const char* magic, size_t n) { return b.size() >= n && std::memcmp(b.data(), magic, n) == 0; };
  if (starts("\x89PNG\r\n\x1a\n", 8)) {
    // The IHDR chunk comes first (PNG spec 5.6): length, "IHDR", width, height (big-endian).
    if (b.size() < 24 || std::memcmp(b.data() + 12, "IHDR", 4) != 0) return std::nullopt;
    h = {"png", Be32(b.data() + 16), Be32(b.data() + 20)};
  } else if (starts("\xff\xd8\xff", 3)) {
    h.format = "jpeg";
    if (!JpegSize(path.c_str(), &h.width, &h.height)) return std::nullopt;
  } else if (starts("BM", 2)) {
    // BITMAPINFOHEADER and later: int32 width, height (negative: top-down); OS/2 core: uint16.
    if (b.size() < 26) return std::nullopt;
    const uint32_t dib = Le32(b.data() + 14);
    if (dib == 12) {
      h = {"bmp", Le16(b.data() + 18), Le16(b.data() + 20)};
    } else {
      const int64_t w = static_cast<int32_t>(Le32(b.data() + 18)), hh = static_cast<int32_t>(Le32(b.data() + 22));
      h = {"bmp", w < 0 ? -w : w, hh < 0 ? -hh : hh};
    }
  } else if (starts("II*\0", 4) || starts("MM\0*", 4)) {
    h.format = "tiff";
    if (!TiffSize(path, &h.width, &h.height)) return std::nullopt;
  } else if (b.size() >= 12 && std::memcmp(b.data(), "RIFF", 4) == 0 && std::memcmp(b.data() + 8, "WEBP", 4) == 0) {
    int w = 0, hh = 0;
    if (!WebPGetInfo(b.data(), b.size(), &w, &hh)) return std::nullopt;
    h = {"webp", w, hh};
  } else if (b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') {
    h.format = "pnm";
    if (!PnmSize(b, &h.width, &h.height)) return std::nullopt;
  } else {
    return std::nullopt;
  }
  return h;
}

cv::Mat ReadImageWithinBudget(const std::string& path, int64_t max_pixels) {
  const std::optional<ImageHeader> header = ReadImageHeader(path);
  BODYFIT_CHECK(header.has_value()) << path << ": cannot decode image (not a JPEG, PNG, BMP, TIFF, WebP or PNM "
                                               "file, or a corrupt header)";
  BODYFIT_CHECK(header->width > 0 && header->height > 0)
      << path << ": cannot decode image (the " << header->format << " header says " << header->width << " x "
      << header->height << " px)";
  const double megapixels = 1e-6 * static_cast<double>(header->width) * static_cast<double>(header->height);
  BODYFIT_CHECK(header->width <= max_pixels && header->height <= max_pixels &&
                header->width * header->height <= max_pixels)
      << path << ": " << header->width << " x " << header->height << " px (" << megapixels
      << " MP) is over the limit of " << 1e-6 * static_cast<double>(max_pixels)
      << " MP (raise it with --max-megapixels)";
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image = cv::Mat();
  }
  BODYFIT_CHECK(!image.empty()) << path << ": cannot decode image";
  BODYFIT_CHECK(static_cast<int64_t>(image.total()) <= max_pixels)
      << path << ": decoded to " << image.cols << " x " << image.rows << " px, over the limit";
  return image;
}

}  // namespace bodyfit
