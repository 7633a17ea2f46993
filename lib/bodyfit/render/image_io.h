// SPDX-License-Identifier: MIT
// Reading photos with a pixel budget: the size is read from the file's header (JPEG through
// libjpeg, TIFF through libtiff, WebP through libwebp; PNG, BMP and PNM from their fixed header
// fields) before anything is decoded, so a small file that declares a huge image is refused
// without allocating it.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace bodyfit {

// Default pixel budget of `bodyfit fit` (--max-megapixels): 100 MP, four times a 24 MP photo.
constexpr int64_t kDefaultMaxImagePixels = 100'000'000;

struct ImageHeader {
  std::string format;  // "jpeg", "png", "bmp", "tiff", "webp", "pnm"
  int64_t width = 0;
  int64_t height = 0;
};

// The format and size declared in the header of the image file at `path`; nullopt if the
// format is not one of the above or the header is unreadable. Reads at most 64 KB (TIFF: the
// first directory). Throws Error if the file cannot be opened.
std::optional<ImageHeader> ReadImageHeader(const std::string& path);

// Decodes the image at `path` as 8-bit BGR (cv::IMREAD_COLOR) after checking its header:
// throws Error("<path>: ...") if it cannot be opened, its format is not recognised, the header
// is corrupt, or width x height exceeds `max_pixels`; and if decoding fails.
cv::Mat ReadImageWithinBudget(const std::string& path, int64_t max_pixels);

}  // namespace bodyfit
