// SPDX-License-Identifier: GPL-3.0-or-later
#include "piv/bspline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace demcal::piv {

namespace {

// In-place prefilter of one line (stride s, n samples) for one pole z, mirror boundaries.
void prefilter_pole(double* d, int n, std::ptrdiff_t s, double z) {
  const int horizon = std::min(n, static_cast<int>(std::ceil(std::log(1e-12) / std::log(std::fabs(z)))));
  double sum = d[0], zk = z;
  for (int k = 1; k < horizon; ++k, zk *= z) sum += zk * d[k * s];
  d[0] = sum;
  for (int k = 1; k < n; ++k) d[k * s] += z * d[(k - 1) * s];
  d[(n - 1) * s] = (z / (z * z - 1)) * (z * d[(n - 2) * s] + d[(n - 1) * s]);
  for (int k = n - 2; k >= 0; --k) d[k * s] = z * (d[(k + 1) * s] - d[k * s]);
}

void prefilter(double* d, int n, std::ptrdiff_t s, int degree) {
  if (n < 2) return;
  const double z3[] = {std::sqrt(3.0) - 2.0};
  const double z5[] = {-0.430575347099973791851434783493520, -0.043096288203264653822712376822550};
  const double* z = degree == 3 ? z3 : z5;
  const int np = degree == 3 ? 1 : 2;
  double lambda = 1;
  for (int p = 0; p < np; ++p) lambda *= (1 - z[p]) * (1 - 1 / z[p]);
  for (int k = 0; k < n; ++k) d[k * s] *= lambda;
  for (int p = 0; p < np; ++p) prefilter_pole(d, n, s, z[p]);
}

inline int mirror(int i, int n) {
  if (n == 1) return 0;
  const int p = 2 * (n - 1);
  i = std::abs(i) % p;
  return i < n ? i : p - i;
}

}  // namespace

BSplineImage::BSplineImage(const Image& im, int degree) : w_(im.width), h_(im.height), degree_(degree) {
  if (degree != 3 && degree != 5) throw InputError("B-spline interpolation: degree must be 3 or 5");
  const std::size_t n = static_cast<std::size_t>(w_) * h_;
  if (im.pixels.size() != n)
    throw InputError("B-spline interpolation: the image holds " + std::to_string(im.pixels.size()) + " pixels, not " +
                     std::to_string(w_) + " x " + std::to_string(h_));
  c_ = BigBuffer<double>(n + kPad);
  v_ = BigBuffer<float>(n);
  for (int k = 0; k < kPad; ++k) c_[n + k] = 0.0;
    // the rows are copied (the first touch of both buffers, spread over the threads) and prefiltered
#pragma omp parallel for schedule(static)
  for (int y = 0; y < h_; ++y) {
    const std::size_t r = static_cast<std::size_t>(y) * w_;
    for (int x = 0; x < w_; ++x) v_[r + x] = im.pixels[r + x], c_[r + x] = im.pixels[r + x];
    prefilter(&c_[r], w_, 1, degree_);
  }
  // columns in blocks of 64: the same recursion, but each step of it runs along a row segment
  // (contiguous memory) instead of down a column (one cache line per pixel)
  constexpr int kBlock = 64;
  const int blocks = (w_ + kBlock - 1) / kBlock;
#pragma omp parallel
  {
    std::vector<double> col(static_cast<std::size_t>(h_) * kBlock);
#pragma omp for schedule(static)
    for (int b = 0; b < blocks; ++b) {
      const int x0 = b * kBlock, nb = std::min(kBlock, w_ - x0);
      for (int y = 0; y < h_; ++y)
        for (int i = 0; i < nb; ++i)
          col[static_cast<std::size_t>(i) * h_ + y] = c_[static_cast<std::size_t>(y) * w_ + x0 + i];
      for (int i = 0; i < nb; ++i) prefilter(&col[static_cast<std::size_t>(i) * h_], h_, 1, degree_);
      for (int y = 0; y < h_; ++y)
        for (int i = 0; i < nb; ++i)
          c_[static_cast<std::size_t>(y) * w_ + x0 + i] = col[static_cast<std::size_t>(i) * h_ + y];
    }
  }
}

void BSplineImage::compute_pixels() const {
  // At pixel centres (t = 0) the weights are constants, so the gradient is a separable filter of
  // the coefficients: gx = Wy (Dx c), gy = Dy (Wx c). Each thread filters its band of rows along x
  // into a ring of `taps` rows (Wx c and Dx c), then combines them down y. The value there is the
  // pixel itself (the spline interpolates), kept from the image.
  double w[6], dw[6];
  weights(degree_, 0.0, w, dw);
  const int taps = degree_ == 3 ? 4 : 6, back = degree_ == 3 ? 1 : 2;
  const std::size_t n = static_cast<std::size_t>(w_) * h_;
  gx_ = BigBuffer<double>(n), gy_ = BigBuffer<double>(n);  // every element written below
#pragma omp parallel
  {
    std::vector<double> ring_a(static_cast<std::size_t>(taps) * w_), ring_d(ring_a.size());
    std::vector<int> held(taps, std::numeric_limits<int>::min());  // the row each ring slot holds (rows may be < 0)
    auto filtered = [&](int row, const double*& ra, const double*& rd) {
      const int slot = ((row % taps) + taps) % taps;
      double* a = &ring_a[static_cast<std::size_t>(slot) * w_];
      double* d = &ring_d[static_cast<std::size_t>(slot) * w_];
      if (held[slot] != row) {
        const double* c = &c_[static_cast<std::size_t>(mirror(row, h_)) * w_];
        for (int x = 0; x < w_; ++x) {
          double sa = 0, sd = 0;
          const bool inside = x - back >= 0 && x - back + taps <= w_;
          for (int i = 0; i < taps; ++i) {
            const double ci = c[inside ? x - back + i : mirror(x - back + i, w_)];
            sa += w[i] * ci, sd += dw[i] * ci;
          }
          a[x] = sa, d[x] = sd;
        }
        held[slot] = row;
      }
      ra = a, rd = d;
    };
#pragma omp for schedule(static)
    for (int y = 0; y < h_; ++y) {
      const double* ra[6];
      const double* rd[6];
      for (int j = 0; j < taps; ++j) filtered(y - back + j, ra[j], rd[j]);
      double* vx = &gx_[static_cast<std::size_t>(y) * w_];
      double* vy = &gy_[static_cast<std::size_t>(y) * w_];
      for (int x = 0; x < w_; ++x) {
        double sx = 0, sy = 0;
        for (int j = 0; j < taps; ++j) sx += w[j] * rd[j][x], sy += dw[j] * ra[j][x];
        vx[x] = sx, vy[x] = sy;
      }
    }
  }
}

double BSplineImage::value_border(double x, double y, double* gx, double* gy) const {
  const double fx = std::floor(x), fy = std::floor(y);
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  double wx[6], dwx[6], wy[6], dwy[6];
  const int taps = degree_ == 3 ? 4 : 6, back = degree_ == 3 ? 1 : 2;
  weights(degree_, x - fx, wx, dwx);
  weights(degree_, y - fy, wy, dwy);
  double v = 0, vx = 0, vy = 0;
  for (int j = 0; j < taps; ++j) {
    const double* c = &c_[static_cast<std::size_t>(mirror(iy - back + j, h_)) * w_];
    double r = 0, rx = 0;
    for (int i = 0; i < taps; ++i) {
      const double ci = c[mirror(ix - back + i, w_)];
      r += wx[i] * ci;
      rx += dwx[i] * ci;
    }
    v += wy[j] * r;
    vx += wy[j] * rx;
    vy += dwy[j] * r;
  }
  if (gx) *gx = vx, *gy = vy;
  return v;
}

}  // namespace demcal::piv
