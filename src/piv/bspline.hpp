// SPDX-License-Identifier: GPL-3.0-or-later
// B-spline interpolation of an image (Unser, Aldroubi & Eden 1991; Thevenaz, Blu & Unser 2000),
// cubic or quintic: the pixel values are prefiltered into B-spline coefficients (causal +
// anti-causal recursive filters, poles sqrt(3) - 2 for degree 3, and -0.4305753471 and
// -0.0430962882 for degree 5, mirror boundaries), so that the spline passes through every pixel
// centre; values and exact gradients anywhere are then a 4 x 4 (cubic) or 6 x 6 (quintic) weighted
// sum. Quintic has far smaller interpolation bias in sub-pixel correlation than cubic, which is
// far smaller than that of bilinear or Keys' bicubic convolution.
#pragma once
#include <cmath>
#include <cstring>
#include <mutex>
#include <vector>

#include "core/big_buffer.hpp"
#include "piv/image.hpp"

namespace demcal::piv {

namespace detail {
template <int Taps>
struct SplineLanes;
// Lanes of the vectorised interpolation: the weight of tap i at fractional part t is the
// polynomial sum_m A_m[i] t^m (the B-spline's pieces, expanded); lanes past the taps are zero.
template <>
struct SplineLanes<6> {
  using V = double __attribute__((vector_size(64)));
  static constexpr double k = 1.0 / 120;
  [[gnu::always_inline]] static V weights(double t) {
    constexpr V a0 = {k, 26 * k, 66 * k, 26 * k, k, 0, 0, 0}, a1 = {-5 * k, -50 * k, 0, 50 * k, 5 * k, 0, 0, 0},
                a2 = {10 * k, 20 * k, -60 * k, 20 * k, 10 * k, 0, 0, 0},
                a3 = {-10 * k, 20 * k, 0, -20 * k, 10 * k, 0, 0, 0},
                a4 = {5 * k, -20 * k, 30 * k, -20 * k, 5 * k, 0, 0, 0},
                a5 = {-k, 5 * k, -10 * k, 10 * k, -5 * k, k, 0, 0};
    return ((((a5 * t + a4) * t + a3) * t + a2) * t + a1) * t + a0;
  }
  [[gnu::always_inline]] static V derivative(double t) {
    constexpr V a1 = {-5 * k, -50 * k, 0, 50 * k, 5 * k, 0, 0, 0},
                a2 = {20 * k, 40 * k, -120 * k, 40 * k, 20 * k, 0, 0, 0},
                a3 = {-30 * k, 60 * k, 0, -60 * k, 30 * k, 0, 0, 0},
                a4 = {20 * k, -80 * k, 120 * k, -80 * k, 20 * k, 0, 0, 0},
                a5 = {-5 * k, 25 * k, -50 * k, 50 * k, -25 * k, 5 * k, 0, 0};
    return (((a5 * t + a4) * t + a3) * t + a2) * t + a1;
  }
};
// The 6 taps of SplineLanes<6> in two 4-lane halves (taps 0-3; taps 4-5 and two zero lanes), for
// the clones whose widest register holds 4 doubles (AVX2) or 2 (SSE2): GCC lowers the 8-lane type
// there through memory, and the AVX2 clone ran quintic no faster than the SSE2 one. The same
// coefficients lane for lane, so the same products and, summed in tap order, the same bits.
struct SplineHalves6 {
  using V = double __attribute__((vector_size(32)));
  static constexpr double k = 1.0 / 120;
  [[gnu::always_inline]] static void weights(double t, V& lo, V& hi) {
    constexpr V a0 = {k, 26 * k, 66 * k, 26 * k}, a1 = {-5 * k, -50 * k, 0, 50 * k},
                a2 = {10 * k, 20 * k, -60 * k, 20 * k}, a3 = {-10 * k, 20 * k, 0, -20 * k},
                a4 = {5 * k, -20 * k, 30 * k, -20 * k}, a5 = {-k, 5 * k, -10 * k, 10 * k};
    constexpr V b0 = {k, 0, 0, 0}, b1 = {5 * k, 0, 0, 0}, b2 = {10 * k, 0, 0, 0}, b3 = {10 * k, 0, 0, 0},
                b4 = {5 * k, 0, 0, 0}, b5 = {-5 * k, k, 0, 0};
    lo = ((((a5 * t + a4) * t + a3) * t + a2) * t + a1) * t + a0;
    hi = ((((b5 * t + b4) * t + b3) * t + b2) * t + b1) * t + b0;
  }
  [[gnu::always_inline]] static void derivative(double t, V& lo, V& hi) {
    constexpr V a1 = {-5 * k, -50 * k, 0, 50 * k}, a2 = {20 * k, 40 * k, -120 * k, 40 * k},
                a3 = {-30 * k, 60 * k, 0, -60 * k}, a4 = {20 * k, -80 * k, 120 * k, -80 * k},
                a5 = {-5 * k, 25 * k, -50 * k, 50 * k};
    constexpr V b1 = {5 * k, 0, 0, 0}, b2 = {20 * k, 0, 0, 0}, b3 = {30 * k, 0, 0, 0}, b4 = {20 * k, 0, 0, 0},
                b5 = {-25 * k, 5 * k, 0, 0};
    lo = (((a5 * t + a4) * t + a3) * t + a2) * t + a1;
    hi = (((b5 * t + b4) * t + b3) * t + b2) * t + b1;
  }
};
template <>
struct SplineLanes<4> {
  using V = double __attribute__((vector_size(32)));
  static constexpr double k = 1.0 / 6;
  [[gnu::always_inline]] static V weights(double t) {
    constexpr V a0 = {k, 4 * k, k, 0}, a1 = {-3 * k, 0, 3 * k, 0}, a2 = {3 * k, -6 * k, 3 * k, 0},
                a3 = {-k, 3 * k, -3 * k, k};
    return ((a3 * t + a2) * t + a1) * t + a0;
  }
  [[gnu::always_inline]] static V derivative(double t) {
    constexpr V a1 = {-3 * k, 0, 3 * k, 0}, a2 = {6 * k, -12 * k, 6 * k, 0}, a3 = {-3 * k, 9 * k, -9 * k, 3 * k};
    return (a3 * t + a2) * t + a1;
  }
};
}  // namespace detail

class BSplineImage {
 public:
  explicit BSplineImage(const Image& im, int degree = 5);  // degree 3 or 5
  int width() const { return w_; }
  int height() const { return h_; }
  int degree() const { return degree_; }
  // Value only (the IC-GN inner loop): inline, fully unrolled for the degree. `Halves`: the quintic
  // taps in two 4-lane halves, the layout of the AVX2 clone (piv/correlate.cpp); the same bits.
  template <bool Halves = false>
  [[gnu::always_inline]] double value(double x, double y) const {
    if (degree_ != 5) return value_taps<4, false>(x, y, nullptr, nullptr);
    return Halves ? value_halves6<false>(x, y, nullptr, nullptr) : value_taps<6, false>(x, y, nullptr, nullptr);
  }
  template <bool Halves = false>
  [[gnu::always_inline]] double value(double x, double y, double& gx, double& gy) const {
    if (degree_ != 5) return value_taps<4, true>(x, y, &gx, &gy);
    return Halves ? value_halves6<true>(x, y, &gx, &gy) : value_taps<6, true>(x, y, &gx, &gy);
  }
  // Value and exact gradient at pixel centre (i, j) (precomputed once: the reference subsets)
  // (computed on the first call: only reference images need them).
  double at_pixel(int i, int j, double& gx, double& gy) const {
    std::call_once(pixels_once_, [this] { compute_pixels(); });
    const std::size_t k = static_cast<std::size_t>(j) * w_ + i;
    gx = gx_[k], gy = gy_[k];
    return v_[k];  // the spline passes through the pixels
  }

  // The pixels and the spline's gradient at every pixel centre, row-major (computed on the first call).
  void pixel_arrays(const float*& v, const double*& gx, const double*& gy) const {
    std::call_once(pixels_once_, [this] { compute_pixels(); });
    v = v_.data(), gx = gx_.data(), gy = gy_.data();
  }

  // Weights of the taps floor(t) - back ... for t in [0, 1) (public for the unit test).
  static void weights(int degree, double t, double* w, double* dw);

 private:
  // One interpolation: the taps' weights of x and y as vectors (lanes = taps; Horner in the
  // fractional part with the per-tap polynomial coefficients), then Taps row loads of Lanes
  // coefficients weighted by wy and summed, dotted with wx. GCC/Clang vector extensions: AVX-512,
  // AVX2 or SSE, whatever the target (or the dispatched clone of the caller that inlines it,
  // core/dispatch.hpp) has. `Grad` also gives the exact gradient.
  template <int Taps, bool Grad>
  [[gnu::always_inline]] double value_taps(double x, double y, double* gx, double* gy) const {
    using V = typename Lanes<Taps>::V;
    constexpr int back = Taps == 6 ? 2 : 1;
    const double fx = std::floor(x), fy = std::floor(y);
    const int ix = static_cast<int>(fx) - back, iy = static_cast<int>(fy) - back;
    if (ix < 0 || iy < 0 || ix + Taps > w_ || iy + Taps > h_) return value_border(x, y, gx, gy);
    const double tx = x - fx, ty = y - fy;
    const V wx = Lanes<Taps>::weights(tx), wy = Lanes<Taps>::weights(ty);
    const double* c = &c_[static_cast<std::size_t>(iy) * w_ + ix];
    [[maybe_unused]] V dwy{};
    if constexpr (Grad) dwy = Lanes<Taps>::derivative(ty);
    V row = load<V>(c), acc = wy[0] * row, accd{};
    if constexpr (Grad) accd = dwy[0] * row;
    for (int j = 1; j < Taps; ++j) {
      row = load<V>(c + static_cast<std::size_t>(j) * w_);
      acc += wy[j] * row;
      if constexpr (Grad) accd += dwy[j] * row;
    }
    if constexpr (Grad) {
      *gx = lane_sum<Taps>(acc * Lanes<Taps>::derivative(tx));
      *gy = lane_sum<Taps>(accd * wx);
    }
    return lane_sum<Taps>(acc * wx);
  }
  // value_taps<6, Grad> with the taps in two 4-lane halves (detail::SplineHalves6): the same bits.
  template <bool Grad>
  [[gnu::always_inline]] double value_halves6(double x, double y, double* gx, double* gy) const {
    using H = detail::SplineHalves6;
    using V = H::V;
    const double fx = std::floor(x), fy = std::floor(y);
    const int ix = static_cast<int>(fx) - 2, iy = static_cast<int>(fy) - 2;
    if (ix < 0 || iy < 0 || ix + 6 > w_ || iy + 6 > h_) return value_border(x, y, gx, gy);
    const double tx = x - fx, ty = y - fy;
    V wxl, wxh, wyl, wyh;
    H::weights(tx, wxl, wxh);
    H::weights(ty, wyl, wyh);
    const double wy[6] = {wyl[0], wyl[1], wyl[2], wyl[3], wyh[0], wyh[1]};
    [[maybe_unused]] double dwy[6] = {};
    if constexpr (Grad) {
      V dl, dh;
      H::derivative(ty, dl, dh);
      dwy[0] = dl[0], dwy[1] = dl[1], dwy[2] = dl[2], dwy[3] = dl[3], dwy[4] = dh[0], dwy[5] = dh[1];
    }
    const double* c = &c_[static_cast<std::size_t>(iy) * w_ + ix];
    V rl = load<V>(c), rh = load<V>(c + 4);
    V accl = wy[0] * rl, acch = wy[0] * rh, accdl{}, accdh{};
    if constexpr (Grad) accdl = dwy[0] * rl, accdh = dwy[0] * rh;
    for (int j = 1; j < 6; ++j) {
      const double* cj = c + static_cast<std::size_t>(j) * w_;
      rl = load<V>(cj), rh = load<V>(cj + 4);
      accl += wy[j] * rl, acch += wy[j] * rh;
      if constexpr (Grad) accdl += dwy[j] * rl, accdh += dwy[j] * rh;
    }
    const auto sum6 = [](V lo, V hi) { return lo[0] + lo[1] + lo[2] + lo[3] + hi[0] + hi[1]; };
    if constexpr (Grad) {
      V dxl, dxh;
      H::derivative(tx, dxl, dxh);
      *gx = sum6(accl * dxl, acch * dxh);
      *gy = sum6(accdl * wxl, accdh * wxh);
    }
    return sum6(accl * wxl, acch * wxh);
  }
  template <class V>
  [[gnu::always_inline]] static V load(const double* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  template <int Taps, class V>
  [[gnu::always_inline]] static double lane_sum(V v) {
    double s = v[0];
    for (int i = 1; i < Taps; ++i) s += v[i];
    return s;
  }
  template <int Taps>
  using Lanes = detail::SplineLanes<Taps>;
  double value_border(double x, double y, double* gx, double* gy) const;  // mirror boundaries
  void compute_pixels() const;

  int w_, h_, degree_;
  static constexpr int kPad = 8;       // zeros after the coefficients: a row load may read 2 past the last
  BigBuffer<double> c_;                // coefficients, row-major, then kPad zeros
  BigBuffer<float> v_;                 // the pixels (the spline's values at the pixel centres)
  mutable BigBuffer<double> gx_, gy_;  // the spline's gradient at every pixel centre
  mutable std::once_flag pixels_once_;
};

inline void BSplineImage::weights(int degree, double t, double* w, double* dw) {
  if (degree == 3) {
    const double t2 = t * t, t3 = t2 * t, u = 1 - t;
    w[0] = u * u * u / 6;
    w[1] = (3 * t3 - 6 * t2 + 4) / 6;
    w[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6;
    w[3] = t3 / 6;
    if (dw) dw[0] = -u * u / 2, dw[1] = (3 * t2 - 4 * t) / 2, dw[2] = (-3 * t2 + 2 * t + 1) / 2, dw[3] = t2 / 2;
    return;
  }
  // quintic, by segment: w_i = beta5(t - (i - 2)), the polynomial piece each tap falls in
  const double u = 1 - t, v = 2 - t, s1 = 1 + t, s2 = 2 + t, w3 = 3 - t;
  const double u2 = u * u, v2 = v * v, t2 = t * t, a2 = s1 * s1, b2 = s2 * s2, w32 = w3 * w3;
  const double u4 = u2 * u2, v4 = v2 * v2, t4 = t2 * t2, a4 = a2 * a2, b4 = b2 * b2, w34 = w32 * w32;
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

}  // namespace demcal::piv
