// SPDX-License-Identifier: GPL-3.0-or-later
#include "piv/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace demcal::piv {

namespace {

std::uint64_t mix(std::uint64_t z) {  // splitmix64
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
double unit(std::uint64_t& s) { return (mix(s++) >> 11) * (1.0 / 9007199254740992.0); }

struct Texture {
  double base;
  double sx[6], sy[6], amp[6], width[6];
};

Texture texture_of(std::int64_t id) {
  std::uint64_t s = mix(static_cast<std::uint64_t>(id) * 7919 + 17);
  Texture t;
  t.base = 110 + 70 * unit(s);
  for (int k = 0; k < 6; ++k) {
    const double a = 2 * M_PI * unit(s), r = 0.75 * std::sqrt(unit(s));
    t.sx[k] = r * std::cos(a), t.sy[k] = r * std::sin(a);
    t.amp[k] = (unit(s) < 0.5 ? -1 : 1) * (40 + 50 * unit(s));
    t.width[k] = 0.18 + 0.2 * unit(s);  // in radii
  }
  return t;
}

// grey level at (xi, eta) in radii from the centre (xi^2 + eta^2 < 1)
double shade(const Texture& t, double xi, double eta) {
  double g = t.base;
  for (int k = 0; k < 6; ++k) {
    const double dx = xi - t.sx[k], dy = eta - t.sy[k];
    g += t.amp[k] * std::exp(-(dx * dx + dy * dy) / (t.width[k] * t.width[k]));
  }
  const double rho2 = xi * xi + eta * eta;
  return g * (0.55 + 0.45 * std::sqrt(std::max(0.0, 1 - rho2)));
}

}  // namespace

ImageScale view_scale(const RenderView& v) { return {1.0 / v.px_per_m, -v.x0 * v.px_per_m, v.z1 * v.px_per_m}; }

Image render_front_view(const std::vector<Vec3>& x, const std::vector<double>& radius,
                        const std::vector<std::int64_t>& id, const RenderView& v) {
  if (x.size() != radius.size() || x.size() != id.size()) throw InputError("render: arrays differ in length");
  if (!(v.x1 > v.x0 && v.z1 > v.z0 && v.px_per_m > 0)) throw InputError("render: empty view window");
  Image im;
  im.width = static_cast<int>(std::ceil((v.x1 - v.x0) * v.px_per_m));
  im.height = static_cast<int>(std::ceil((v.z1 - v.z0) * v.px_per_m));
  constexpr int kSub = 3;
  const std::size_t np = static_cast<std::size_t>(im.width) * im.height;
  std::vector<double> acc(np * kSub * kSub, v.background);
  std::vector<double> depth(np * kSub * kSub, std::numeric_limits<double>::infinity());
  for (std::size_t p = 0; p < x.size(); ++p) {
    const double r = radius[p], cx = (x[p].x - v.x0) * v.px_per_m, cz = (v.z1 - x[p].z) * v.px_per_m;
    const double rp = r * v.px_per_m;
    const int c0 = std::max(0, static_cast<int>(std::floor(cx - rp - 1))),
              c1 = std::min(im.width - 1, static_cast<int>(std::ceil(cx + rp + 1)));
    const int r0 = std::max(0, static_cast<int>(std::floor(cz - rp - 1))),
              r1 = std::min(im.height - 1, static_cast<int>(std::ceil(cz + rp + 1)));
    if (c0 > c1 || r0 > r1) continue;
    const Texture t = texture_of(id[p]);
    for (int row = r0; row <= r1; ++row)
      for (int col = c0; col <= c1; ++col)
        for (int sj = 0; sj < kSub; ++sj)
          for (int si = 0; si < kSub; ++si) {
            const double px = col + (si + 0.5) / kSub - 0.5, pz = row + (sj + 0.5) / kSub - 0.5;
            const double xi = (px - cx) / rp, eta = -(pz - cz) / rp;  // eta up
            if (xi * xi + eta * eta >= 1) continue;
            const std::size_t k = ((static_cast<std::size_t>(row) * im.width + col) * kSub + sj) * kSub + si;
            const double d = x[p].y - r * std::sqrt(1 - xi * xi - eta * eta);  // the visible surface's y
            if (d >= depth[k]) continue;
            depth[k] = d;
            acc[k] = shade(t, xi, eta);
          }
  }
  im.pixels.resize(np);
  for (std::size_t q = 0; q < np; ++q) {
    double s = 0;
    for (int k = 0; k < kSub * kSub; ++k) s += acc[q * kSub * kSub + k];
    im.pixels[q] = static_cast<float>(std::clamp(std::round(s / (kSub * kSub)), 0.0, 255.0));  // 8-bit, as a camera
  }
  return im;
}

}  // namespace demcal::piv
