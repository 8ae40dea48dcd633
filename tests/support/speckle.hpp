// SPDX-License-Identifier: GPL-3.0-or-later
// Synthetic speckle images with an exactly known displacement field, for the PIV tests: the
// reference is a sum of Gaussian blobs (analytic, so it can be evaluated anywhere); the deformed
// image shows at pixel x the reference at the material point X with x = X + u(X) (solved by
// fixed-point iteration), then 8-bit quantised, with optional Gaussian noise.
#pragma once
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "piv/image.hpp"

namespace demcal::testing {

struct Speckle {
  int width, height;
  double radius;                    // blob radius (1/e), px
  std::vector<double> bx, by, amp;  // blobs
  std::vector<std::vector<int>> bucket;
  int cell, ncx, ncy;

  Speckle(int w, int h, double r = 2.0, double density = 0.6, unsigned seed = 1) : width(w), height(h), radius(r) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(-10, w + 10), uy(-10, h + 10), ua(0.5, 1.0);
    const int n = static_cast<int>(density * (w + 20) * (h + 20) / (M_PI * r * r));
    cell = static_cast<int>(std::ceil(4 * r));
    ncx = (w + 20) / cell + 2, ncy = (h + 20) / cell + 2;
    bucket.resize(static_cast<std::size_t>(ncx) * ncy);
    for (int k = 0; k < n; ++k) {
      bx.push_back(ux(rng)), by.push_back(uy(rng)), amp.push_back(ua(rng));
      bucket[index(bx.back(), by.back())].push_back(k);
    }
  }
  std::size_t index(double x, double y) const {
    const int i = std::clamp(static_cast<int>((x + 10) / cell), 0, ncx - 1);
    const int j = std::clamp(static_cast<int>((y + 10) / cell), 0, ncy - 1);
    return static_cast<std::size_t>(j) * ncx + i;
  }
  double intensity(double x, double y) const {
    const int i0 = static_cast<int>((x + 10) / cell), j0 = static_cast<int>((y + 10) / cell);
    double s = 0;
    for (int j = j0 - 1; j <= j0 + 1; ++j)
      for (int i = i0 - 1; i <= i0 + 1; ++i) {
        if (i < 0 || j < 0 || i >= ncx || j >= ncy) continue;
        for (int k : bucket[static_cast<std::size_t>(j) * ncx + i]) {
          const double dx = x - bx[k], dy = y - by[k];
          s += amp[k] * std::exp(-(dx * dx + dy * dy) / (radius * radius));
        }
      }
    return s;
  }
  // The image of the material displaced by u(X, Y) -> (u, v).
  piv::Image render(const std::function<void(double, double, double&, double&)>& disp, double noise = 0.0,
                    unsigned noise_seed = 7) const {
    piv::Image im;
    im.width = width, im.height = height;
    im.pixels.resize(static_cast<std::size_t>(width) * height);
    std::mt19937 rng(noise_seed);
    std::normal_distribution<double> n01(0, 1);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        double X = x, Y = y, u = 0, v = 0;
        for (int it = 0; it < 50; ++it) {  // x = X + u(X): fixed point
          disp(X, Y, u, v);
          const double nX = x - u, nY = y - v;
          const bool done = std::fabs(nX - X) + std::fabs(nY - Y) < 1e-12;
          X = nX, Y = nY;
          if (done) break;
        }
        double g = 40 + 180 * std::min(1.2, intensity(X, Y)) / 1.2;
        if (noise > 0) g += noise * n01(rng);
        im.pixels[static_cast<std::size_t>(y) * width + x] = static_cast<float>(std::clamp(std::round(g), 0.0, 255.0));
      }
    return im;
  }
};

}  // namespace demcal::testing
