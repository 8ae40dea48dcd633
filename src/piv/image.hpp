// SPDX-License-Identifier: GPL-3.0-or-later
// Grey-level images for the PIV: float pixels, row-major, (0,0) the upper-left pixel with pixel
// centres at integer coordinates, x right and y down (the DIC Challenge convention).
#pragma once
#include <string>
#include <vector>

namespace demcal::piv {

struct Image {
  int width = 0, height = 0;
  std::vector<float> pixels;  // row-major, pixels[y * width + x]
  float at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

// Reads PNG, TIFF, JPEG or BMP, 8- or 16-bit, grey or colour (colour is converted to grey with
// OpenCV's luminance weights). InputError naming the file if it cannot be read.
Image load_image(const std::string& path);

// An image from memory (e.g. rendered from a DEM snapshot): 8-bit or float grey levels.
Image image_from_bytes(int width, int height, const unsigned char* grey);

// Gaussian low-pass with standard deviation sigma px (OpenCV, kernel +- 3 sigma); sigma <= 0: a copy.
Image gaussian_blur(const Image& im, double sigma);

// Writes an 8-bit grey PNG (values clamped to [0, 255]).
void save_image_png(const std::string& path, const Image& im);

}  // namespace demcal::piv
