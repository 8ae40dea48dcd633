#include "piv/bspline.hpp"

#include <algorithm>
#include <cmath>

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

// Weights (and derivative weights) of the samples floor(x) - 1 .. floor(x) + 2 (cubic) or
// floor(x) - 2 .. floor(x) + 3 (quintic), t = x - floor(x) in [0, 1).
inline void weights3(double t, double* w, double* dw) {
  const double t2 = t * t, t3 = t2 * t, u = 1 - t;
  w[0] = u * u * u / 6;
  w[1] = (3 * t3 - 6 * t2 + 4) / 6;
  w[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6;
  w[3] = t3 / 6;
  dw[0] = -u * u / 2;
  dw[1] = (3 * t2 - 4 * t) / 2;
  dw[2] = (-3 * t2 + 2 * t + 1) / 2;
  dw[3] = t2 / 2;
}

// Quintic weights by segment (w_i = beta5(t - (i - 2)), the polynomial piece each tap falls in).
inline void weights5(double t, double* w, double* dw) {
  const double u = 1 - t, v = 2 - t, s1 = 1 + t, s2 = 2 + t;
  const double u2 = u * u, v2 = v * v, t2 = t * t, a2 = s1 * s1, b2 = s2 * s2;
  const double u4 = u2 * u2, v4 = v2 * v2, t4 = t2 * t2, a4 = a2 * a2, b4 = b2 * b2, w3 = 3 - t, w32 = w3 * w3;
  const double w34 = w32 * w32;
  constexpr double k = 1.0 / 120;
  w[0] = k * u4 * u;
  w[1] = k * (v4 * v - 6 * u4 * u);
  w[2] = k * (w34 * w3 - 6 * v4 * v + 15 * u4 * u);
  w[3] = k * (b4 * s2 - 6 * a4 * s1 + 15 * t4 * t);
  w[4] = k * (a4 * s1 - 6 * t4 * t);
  w[5] = k * t4 * t;
  if (!dw) return;
  dw[0] = -5 * k * u4;
  dw[1] = k * (-5 * v4 + 30 * u4);
  dw[2] = k * (-5 * w34 + 30 * v4 - 75 * u4);
  dw[3] = k * (5 * b4 - 30 * a4 + 75 * t4);
  dw[4] = k * (5 * a4 - 30 * t4);
  dw[5] = 5 * k * t4;
}

inline int mirror(int i, int n) {
  if (n == 1) return 0;
  const int p = 2 * (n - 1);
  i = std::abs(i) % p;
  return i < n ? i : p - i;
}

}  // namespace

BSplineImage::BSplineImage(const Image& im, int degree)
    : w_(im.width), h_(im.height), degree_(degree), c_(im.pixels.begin(), im.pixels.end()) {
  if (degree != 3 && degree != 5) throw InputError("B-spline interpolation: degree must be 3 or 5");
  for (int y = 0; y < h_; ++y) prefilter(&c_[static_cast<std::size_t>(y) * w_], w_, 1, degree_);
  for (int x = 0; x < w_; ++x) prefilter(&c_[x], h_, w_, degree_);
}

double BSplineImage::value(double x, double y) const {
  const double fx = std::floor(x), fy = std::floor(y);
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  double wx[6], wy[6], dummy[6];
  const int taps = degree_ == 3 ? 4 : 6, back = degree_ == 3 ? 1 : 2;
  if (degree_ == 3) weights3(x - fx, wx, dummy), weights3(y - fy, wy, dummy);
  else weights5(x - fx, wx, nullptr), weights5(y - fy, wy, nullptr);
  const bool inside = ix >= back && iy >= back && ix + taps - back < w_ && iy + taps - back < h_;
  double v = 0;
  if (inside) {
    const double* c = &c_[static_cast<std::size_t>(iy - back) * w_ + (ix - back)];
    for (int j = 0; j < taps; ++j, c += w_) {
      double r = 0;
      for (int i = 0; i < taps; ++i) r += wx[i] * c[i];
      v += wy[j] * r;
    }
    return v;
  }
  for (int j = 0; j < taps; ++j) {
    const double* c = &c_[static_cast<std::size_t>(mirror(iy - back + j, h_)) * w_];
    double r = 0;
    for (int i = 0; i < taps; ++i) r += wx[i] * c[mirror(ix - back + i, w_)];
    v += wy[j] * r;
  }
  return v;
}

double BSplineImage::value(double x, double y, double& gx, double& gy) const {
  const double fx = std::floor(x), fy = std::floor(y);
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  double wx[6], dwx[6], wy[6], dwy[6];
  const int taps = degree_ == 3 ? 4 : 6, back = degree_ == 3 ? 1 : 2;
  if (degree_ == 3) weights3(x - fx, wx, dwx), weights3(y - fy, wy, dwy);
  else weights5(x - fx, wx, dwx), weights5(y - fy, wy, dwy);
  double v = 0, vx = 0, vy = 0;
  const bool inside = ix >= back && iy >= back && ix + taps - back < w_ && iy + taps - back < h_;
  for (int j = 0; j < taps; ++j) {
    const int row = inside ? iy - back + j : mirror(iy - back + j, h_);
    const double* c = &c_[static_cast<std::size_t>(row) * w_];
    double r = 0, rx = 0;
    for (int i = 0; i < taps; ++i) {
      const double ci = c[inside ? ix - back + i : mirror(ix - back + i, w_)];
      r += wx[i] * ci;
      rx += dwx[i] * ci;
    }
    v += wy[j] * r;
    vx += wy[j] * rx;
    vy += dwy[j] * r;
  }
  gx = vx;
  gy = vy;
  return v;
}

}  // namespace demcal::piv
