// SPDX-License-Identifier: GPL-3.0-or-later
#include "piv/correlate.hpp"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <queue>
#include <sstream>

#include "core/dispatch.hpp"
#include "core/error.hpp"

namespace demcal::piv {

const char* flag_name(Flag f) {
  switch (f) {
    case Flag::Valid:
      return "valid";
    case Flag::LowCorrelation:
      return "low correlation";
    case Flag::NotConverged:
      return "not converged";
    case Flag::OutsideImage:
      return "outside the image";
    default:
      return "unreached";
  }
}

std::string seed_text(const SeedReport& r) {
  if (r.subset < 0) return "not seeded";
  std::ostringstream m;
  m.setf(std::ios::fixed);
  m.precision(1);
  m << "seed (" << r.x << ", " << r.y << ") px";
  if (r.given) {
    if (r.moved_px > 0)
      m << " (the subset nearest the given (" << r.given_x << ", " << r.given_y << "), " << r.moved_px << " px away)";
    else
      m << " (as given)";
  } else {
    if (r.tries == 1)
      m << " (the subset nearest the region's centre)";
    else
      m << " (subset " << r.tries << " in order of distance from the region's centre: the " << r.tries - 1
        << " nearer did not correlate)";
  }
  if (r.searched)
    m << ", integer search (" << std::showpos << r.search_du << ", " << r.search_dv << std::noshowpos << ") px";
  m.precision(4);
  m << ", ZNCC " << r.zncc;
  m << "; "
    << (r.extra_seeds == 0 ? std::string("no extra seeds")
                           : std::to_string(r.extra_seeds) + " extra seed" + (r.extra_seeds > 1 ? "s" : "") +
                                 " for islands the propagation did not reach");
  return m.str();
}

int PivField::valid_count() const {
  int n = 0;
  for (const auto& s : subsets) n += s.valid();
  return n;
}

namespace {

bool inside_polygon(const std::vector<Point2>& p, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
    if (((p[i].y > y) != (p[j].y > y)) && (x < (p[j].x - p[i].x) * (y - p[i].y) / (p[j].y - p[i].y) + p[i].x)) in = !in;
  return in;
}

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// The reference subset: centred grey levels, steepest-descent images (structure of arrays, so
// that the sums over the subset vectorise) and the inverse Hessian. One per thread, re-used.
struct RefSubset {
  std::vector<double> off_x, off_y, f;  // offsets from the centre; f - mean
  std::vector<double> J[6];             // dC/dp per pixel: gx, gx dx, gx dy, gy, gy dx, gy dy
  double df = 0;                        // sqrt(sum (f - mean)^2)
  Mat6 Hinv;
  Eigen::Matrix2d H0inv;  // translation only (shape_order 0)
  bool ok = false;
};

// A sum over a subset's pixels in an order that no lane width changes: kLanes partial sums (pixel
// k goes to partial sum k % kLanes), added pairwise at the end. Each clone of the kernels
// (core/dispatch.hpp) vectorises the partial sums at its own width (2, 4 or 8 doubles) without
// reordering them, so every clone, like every thread count, gives the same bits; an `omp simd`
// reduction would keep one partial sum per lane of the clone, and the SSE2, AVX2 and AVX-512
// clones differed in the last bits of 308 of 312 subsets (issue 29).
constexpr std::size_t kLanes = 8;
template <class Term>
[[gnu::always_inline]] inline double lane_sum(std::size_t n, Term term) {
  double acc[kLanes] = {};
  std::size_t k = 0;
  for (; k + kLanes <= n; k += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) acc[l] += term(k + l);
  for (std::size_t l = 0; k < n; ++k, ++l) acc[l] += term(k);
  return ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]));
}

// Per-thread scratch of the IC-GN: the deformed subset's grey levels.
struct Scratch {
  RefSubset ref;
  std::vector<double> g;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

template <bool Halves>  // the quintic layout (piv/bspline.hpp): the AVX2 clone's
[[gnu::always_inline]] inline void reference_subset_body(const BSplineImage& F, double x, double y, int S,
                                                         RefSubset& r) {
  const double h = 0.5 * (S - 1);
  const std::size_t n = static_cast<std::size_t>(S) * S;
  r.off_x.resize(n), r.off_y.resize(n), r.f.resize(n);
  for (auto& j : r.J) j.resize(n);
  double* gx = r.J[0].data();
  double* gy = r.J[3].data();
  // pixel-centred subsets (every first-frame subset: make_grid puts them there) read the
  // precomputed pixel values and gradients
  const double x0 = x - h, y0 = y - h;
  const bool on_pixels =
      x0 == std::floor(x0) && y0 == std::floor(y0) && x0 >= 0 && y0 >= 0 && x0 + S <= F.width() && y0 + S <= F.height();
  const float* pv = nullptr;
  const double *pgx = nullptr, *pgy = nullptr;
  if (on_pixels) F.pixel_arrays(pv, pgx, pgy);
  for (int j = 0, k = 0; j < S; ++j)
    for (int i = 0; i < S; ++i, ++k) {
      const double dx = i - h, dy = j - h;
      if (on_pixels) {
        const std::size_t q = static_cast<std::size_t>(y0 + j) * F.width() + static_cast<std::size_t>(x0 + i);
        r.f[k] = pv[q], gx[k] = pgx[q], gy[k] = pgy[q];
      } else {
        r.f[k] = F.value<Halves>(x + dx, y + dy, gx[k], gy[k]);
      }
      r.off_x[k] = dx, r.off_y[k] = dy;
    }
  double* f = r.f.data();
  const double mean = lane_sum(n, [&](std::size_t k) { return f[k]; }) / n;
  const double ss = lane_sum(n, [&](std::size_t k) {
    f[k] -= mean;
    return f[k] * f[k];
  });
  r.df = std::sqrt(ss);
  for (std::size_t k = 0; k < n; ++k) {
    r.J[1][k] = gx[k] * r.off_x[k], r.J[2][k] = gx[k] * r.off_y[k];
    r.J[4][k] = gy[k] * r.off_x[k], r.J[5][k] = gy[k] * r.off_y[k];
  }
  Mat6 H;
  for (int a = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b) {
      const double* ja = r.J[a].data();
      const double* jb = r.J[b].data();
      H(a, b) = H(b, a) = lane_sum(n, [&](std::size_t k) { return ja[k] * jb[k]; });
    }
  Eigen::FullPivLU<Mat6> lu(H);
  r.ok = r.df > 1e-9 && lu.isInvertible();
  if (r.ok) r.Hinv = lu.inverse();
  Eigen::Matrix2d h0;
  h0 << H(0, 0), H(0, 3), H(3, 0), H(3, 3);
  if (r.ok) r.H0inv = h0.inverse();
}

Eigen::Matrix3d warp_matrix(const Vec6& p) {
  Eigen::Matrix3d m;
  m << 1 + p(1), p(2), p(0), p(4), 1 + p(5), p(3), 0, 0, 1;
  return m;
}

// The quintic taps in two 4-lane halves in the AVX2 clone only: there the 8-lane type ran no
// faster than in the SSE2 clone (results/bench/clones_piv.md), and the halves run a camera frame
// about 2.5x faster; the SSE2 and AVX-512 clones are faster with the 8 lanes (CHANGELOG).
DEMCAL_KERNEL_CLONES_EACH(void, reference_subset, reference_subset_body<false>, reference_subset_body<true>,
                          reference_subset_body<false>,
                          (const BSplineImage& F, double x, double y, int S, RefSubset& r), (F, x, y, S, r))

// IC-GN from the shape parameters in s (u, ux, uy, v, vx, vy); writes them back with ZNCC and flag.
template <bool Halves>  // as reference_subset_body
[[gnu::always_inline]] inline void icgn_body(const RefSubset& r, const BSplineImage& G, Subset& s,
                                             const PivSettings& st, std::vector<double>& g) {
  if (!r.ok) {
    s.flag = Flag::LowCorrelation;  // a featureless subset: no contrast to correlate
    s.zncc = 0;
    return;
  }
  Vec6 p;
  p << s.u, s.ux, s.uy, s.v, s.vx, s.vy;
  const std::size_t n = r.f.size();
  g.resize(n);
  const double half = 0.5 * (st.subset - 1);
  const double xmax = G.width() - 0.5, ymax = G.height() - 0.5;  // within the pixels' area
  const double* ox = r.off_x.data();
  const double* oy = r.off_y.data();
  const double* f = r.f.data();
  s.flag = Flag::NotConverged;
  for (int it = 1; it <= st.max_iterations; ++it) {
    s.iterations = it;
    // the warp is affine: the subset stays inside the image when its four corners do
    const double cx = s.x + p(0), cy = s.y + p(3), ax = 1 + p(1), bx = p(2), ay = p(4), by = 1 + p(5);
    for (const double dx : {-half, half})
      for (const double dy : {-half, half}) {
        const double xw = cx + ax * dx + bx * dy, yw = cy + ay * dx + by * dy;
        if (!(xw >= -0.5 && yw >= -0.5 && xw <= xmax && yw <= ymax)) {
          s.flag = Flag::OutsideImage;
          return;
        }
      }
    double gm = 0;
    for (std::size_t k = 0; k < n; ++k) {
      g[k] = G.value<Halves>(cx + ax * ox[k] + bx * oy[k], cy + ay * ox[k] + by * oy[k]);
      gm += g[k];
    }
    gm /= n;
    double* gp = g.data();
    const double dg = std::sqrt(lane_sum(n, [&](std::size_t k) {
      gp[k] -= gm;
      return gp[k] * gp[k];
    }));
    if (!(dg > 1e-9)) {
      s.flag = Flag::LowCorrelation;
      return;
    }
    // e = (df / dg) g - f: b = J^T e; ZNSSD C = sum (f / df - g / dg)^2 = 2 - 2 (f . g) / (df dg)
    const double ratio = r.df / dg;
    double b[6];
    for (int m = 0; m < 6; ++m) {
      const double* jm = r.J[m].data();
      b[m] = lane_sum(n, [&](std::size_t k) { return jm[k] * (ratio * gp[k] - f[k]); });
    }
    const double fg = lane_sum(n, [&](std::size_t k) { return f[k] * gp[k]; });
    s.zncc = fg / (r.df * dg);
    Vec6 dp = Vec6::Zero();
    if (st.shape_order == 0) {
      const Eigen::Vector2d d = r.H0inv * Eigen::Vector2d(b[0], b[3]);
      dp(0) = d(0), dp(3) = d(1);
    } else {
      dp = r.Hinv * Eigen::Map<const Vec6>(b);
    }
    const Eigen::Matrix3d m = warp_matrix(p) * warp_matrix(dp).inverse();
    p << m(0, 2), m(0, 0) - 1, m(0, 1), m(1, 2), m(1, 0), m(1, 1) - 1;
    const double norm = std::sqrt(dp(0) * dp(0) + dp(3) * dp(3) +
                                  half * half * (dp(1) * dp(1) + dp(2) * dp(2) + dp(4) * dp(4) + dp(5) * dp(5)));
    if (!std::isfinite(norm)) break;
    if (norm < st.convergence) {
      s.flag = Flag::Valid;
      break;
    }
  }
  s.u = p(0), s.ux = p(1), s.uy = p(2), s.v = p(3), s.vx = p(4), s.vy = p(5);
  if (s.flag == Flag::Valid && s.zncc < st.cc_valid) s.flag = Flag::LowCorrelation;
}

DEMCAL_KERNEL_CLONES_EACH(void, icgn, icgn_body<false>, icgn_body<true>, icgn_body<false>,
                          (const RefSubset& r, const BSplineImage& G, Subset& s, const PivSettings& st,
                           std::vector<double>& g),
                          (r, G, s, st, g))

// The reference subset at (x, y) and IC-GN from s, in this thread's scratch.
void solve_subset(const BSplineImage& F, const BSplineImage& G, Subset& s, const PivSettings& st) {
  Scratch& w = scratch();
  reference_subset(F, s.x, s.y, st.subset, w.ref);
  icgn(w.ref, G, s, st, w.g);
}

// Integer displacement at a subset by ZNCC over +- radius px around the guess.
bool integer_search(const RefSubset& r, const Image& def, const Subset& s, int S, int radius, int& du, int& dv) {
  cv::Mat tpl(S, S, CV_32F);
  for (int j = 0; j < S; ++j)
    for (int i = 0; i < S; ++i) tpl.at<float>(j, i) = static_cast<float>(r.f[static_cast<std::size_t>(j) * S + i]);
  const double h = 0.5 * (S - 1);
  const int cx = static_cast<int>(std::lround(s.x + s.u - h)), cy = static_cast<int>(std::lround(s.y + s.v - h));
  const int x0 = std::max(0, cx - radius), y0 = std::max(0, cy - radius);
  const int x1 = std::min(def.width - S, cx + radius), y1 = std::min(def.height - S, cy + radius);
  if (x1 < x0 || y1 < y0) return false;
  cv::Mat win(y1 - y0 + S, x1 - x0 + S, CV_32F);
  for (int j = 0; j < win.rows; ++j)
    for (int i = 0; i < win.cols; ++i) win.at<float>(j, i) = def.at(x0 + i, y0 + j);
  cv::Mat res;
  cv::matchTemplate(win, tpl, res, cv::TM_CCOEFF_NORMED);
  double best;
  cv::Point loc;
  cv::minMaxLoc(res, nullptr, &best, nullptr, &loc);
  // template top-left at (x0 + loc.x, y0 + loc.y): the subset centre moved there + h
  du = static_cast<int>(std::lround(x0 + loc.x + h - s.x));
  dv = static_cast<int>(std::lround(y0 + loc.y + h - s.y));
  return std::isfinite(best);
}

// Why the seed candidates were rejected, for a message that says what really happened: a
// candidate whose IC-GN did not converge is reported as such with its iteration count, whatever
// its ZNCC; only a converged one below cc_seed is a low correlation.
struct SeedRejections {
  int not_converged = 0, low = 0, other = 0, most_iterations = 0;
  double best_low_cc = -2, best_unconverged_cc = -2;
  std::string other_flag;
  void add(const Subset& sub, double cc_seed) {
    if (sub.flag == Flag::NotConverged) {
      ++not_converged;
      most_iterations = std::max(most_iterations, sub.iterations);
      best_unconverged_cc = std::max(best_unconverged_cc, sub.zncc);
    } else if (sub.valid() && sub.zncc < cc_seed) {
      ++low;
      best_low_cc = std::max(best_low_cc, sub.zncc);
    } else {
      ++other;
      other_flag = flag_name(sub.flag);
    }
    cc_seed_ = cc_seed;
  }
  std::string text(int max_iterations) const {
    std::ostringstream m;
    const char* sep = "";
    if (not_converged > 0) {
      m << not_converged << " candidate(s) did not converge within " << std::max(most_iterations, max_iterations)
        << " IC-GN iterations (ZNCC at the last iterate " << best_unconverged_cc << ")";
      sep = "; ";
    }
    if (low > 0) {
      m << sep << low << " converged below cc_seed " << cc_seed_ << " (best ZNCC " << best_low_cc << ")";
      sep = "; ";
    }
    if (other > 0) m << sep << other << " rejected as '" << other_flag << "'";
    if (not_converged + low + other == 0) m << "no candidate had a usable reference subset (too little texture)";
    return m.str();
  }

 private:
  double cc_seed_ = 0;
};

}  // namespace

PivField make_grid(int width, int height, const PivSettings& s) {
  if (s.subset < 5) throw InputError("PIV: subset size " + std::to_string(s.subset) + " px is below 5");
  if (s.step < 1) throw InputError("PIV: step must be >= 1 px");
  const double h = 0.5 * (s.subset - 1);  // the whole subset inside the image
  double x0 = s.roi.x0, y0 = s.roi.y0, x1 = s.roi.x1, y1 = s.roi.y1;
  if (!s.roi.polygon.empty()) {
    x0 = x1 = s.roi.polygon[0].x, y0 = y1 = s.roi.polygon[0].y;
    for (const auto& q : s.roi.polygon)
      x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
  } else if (x0 == 0 && x1 == 0 && y0 == 0 && y1 == 0) {
    x1 = width - 1, y1 = height - 1;
  }
  x0 = std::max(x0, h), y0 = std::max(y0, h), x1 = std::min(x1, width - 1 - h), y1 = std::min(y1, height - 1 - h);
  PivField f;
  if (x1 < x0 || y1 < y0) throw InputError("PIV: the region of interest holds no whole subset");
  // the first node is where a subset covers whole pixels: an integer for odd sizes, a half pixel
  // for even ones (x - h integer); the reference subsets then read the precomputed pixels
  const double sx = h + std::ceil(x0 - h), sy = h + std::ceil(y0 - h);
  f.x_first = sx, f.y_first = sy, f.step = s.step;
  f.nx = static_cast<int>(std::floor((x1 - sx) / s.step)) + 1;
  f.ny = static_cast<int>(std::floor((y1 - sy) / s.step)) + 1;
  f.node.assign(static_cast<std::size_t>(f.nx) * f.ny, -1);
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const double x = sx + i * s.step, y = sy + j * s.step;
      if (!s.roi.polygon.empty() && !inside_polygon(s.roi.polygon, x, y)) continue;
      bool masked = false;
      for (const auto& m : s.roi.masks) masked |= inside_polygon(m, x, y);
      if (masked) continue;
      f.node[static_cast<std::size_t>(j) * f.nx + i] = static_cast<int>(f.subsets.size());
      Subset sub;
      sub.x = x, sub.y = y;
      f.subsets.push_back(sub);
    }
  if (f.subsets.empty()) throw InputError("PIV: every subset of the region of interest is masked");
  return f;
}

PivField correlate(const Image& ref, const Image& def, PivField grid, const PivSettings& s, bool use_guess) {
  if (s.gauss_sigma > 0) {
    const Image a = gaussian_blur(ref, s.gauss_sigma), b = gaussian_blur(def, s.gauss_sigma);
    return correlate(a, BSplineImage(a, s.interpolation), b, BSplineImage(b, s.interpolation), std::move(grid), s,
                     use_guess);
  }
  return correlate(ref, BSplineImage(ref, s.interpolation), def, BSplineImage(def, s.interpolation), std::move(grid), s,
                   use_guess);
}

namespace {

void check_correlation_settings(const Image& def, const BSplineImage& G, const PivSettings& s) {
  if (def.width != G.width() || def.height != G.height()) throw InputError("PIV: image and interpolant differ in size");
  if (!(s.cc_seed > -1 && s.cc_seed <= 1 && s.cc_valid > -1 && s.cc_valid <= 1))
    throw InputError("PIV: cc_seed and cc_valid must be in (-1, 1]");
  if (s.search_radius < 0) throw InputError("PIV: search_radius must be >= 0");
  if (s.shape_order != 0 && s.shape_order != 1) throw InputError("PIV: shape_order must be 0 or 1");
}

// The seed candidates: every subset, nearest the given seed position (or the grid's centre) first.
std::vector<int> seed_order(const PivField& f, const PivSettings& s, const Image& def) {
  std::vector<int> order(f.subsets.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  Point2 c{0, 0};
  if (s.seed) {
    c = *s.seed;
    if (!(c.x >= 0 && c.y >= 0 && c.x <= def.width - 1 && c.y <= def.height - 1))
      throw InputError("PIV: the seed (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ") px lies outside the " +
                       std::to_string(def.width) + " x " + std::to_string(def.height) + " px image");
  } else {
    for (const auto& sub : f.subsets) c.x += sub.x, c.y += sub.y;
    c.x /= f.subsets.size(), c.y /= f.subsets.size();
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const auto d = [&](int k) { return std::hypot(f.subsets[k].x - c.x, f.subsets[k].y - c.y); };
    return d(a) < d(b);
  });
  return order;
}

// Reliability-guided correlation of one image pair: seeds, and the propagation from each seed to
// its neighbours, the best-correlated first.
class Guided {
 public:
  Guided(const BSplineImage& F, const Image& def, const BSplineImage& G, PivField& f, const PivSettings& s,
         bool use_guess)
      : F_(F),
        def_(def),
        G_(G),
        f_(f),
        s_(s),
        use_guess_(use_guess),
        guess_(f.subsets),
        done_(f.subsets.size(), 0),
        node_of_(f.subsets.size()) {
    for (auto& sub : f_.subsets) {
      const double x = sub.x, y = sub.y;
      sub = Subset{};
      sub.x = x, sub.y = y;
    }
    for (std::size_t n = 0; n < f_.node.size(); ++n)
      if (f_.node[n] >= 0) node_of_[f_.node[n]] = static_cast<int>(n);
  }

  // One seed attempt at subset k: the guess (a sequence's previous frame), an integer search where
  // search_radius > 0, then IC-GN; accepted when valid with ZNCC >= cc_seed, else reset.
  bool try_seed(int k) {
    Subset& sub = f_.subsets[k];
    if (use_guess_)
      sub.u = guess_[k].u, sub.v = guess_[k].v, sub.ux = guess_[k].ux, sub.uy = guess_[k].uy, sub.vx = guess_[k].vx,
      sub.vy = guess_[k].vy;
    Scratch& w = scratch();
    reference_subset(F_, sub.x, sub.y, s_.subset, w.ref);
    const RefSubset& r = w.ref;
    if (!r.ok) return false;
    int du = 0, dv = 0;
    bool searched = false;
    if (s_.search_radius > 0 && integer_search(r, def_, sub, s_.subset, s_.search_radius, du, dv)) {
      // the search gives the whole displacement from the reference position (the guess only
      // centred its window), so it replaces the guess rather than adding to it
      sub.u = du, sub.v = dv;
      sub.ux = sub.uy = sub.vx = sub.vy = 0;
      searched = true;
    }
    icgn(r, G_, sub, s_, w.g);
    if (sub.valid() && sub.zncc >= s_.cc_seed) {
      if (f_.seeding.subset < 0) {  // the first seed: what the log reports
        f_.seeding.subset = k, f_.seeding.x = sub.x, f_.seeding.y = sub.y, f_.seeding.zncc = sub.zncc;
        f_.seeding.searched = searched, f_.seeding.search_du = du, f_.seeding.search_dv = dv;
      } else {
        ++f_.seeding.extra_seeds;
      }
      return true;
    }
    reasons_.add(sub, s_.cc_seed);
    const Flag why = sub.flag == Flag::Valid ? Flag::LowCorrelation : sub.flag;  // valid, but below cc_seed
    sub = Subset{sub.x, sub.y};
    sub.flag = why;  // what the attempt found (the propagation may still reach it)
    return false;
  }

  // The first seed: the given position, or the first of the 20 nodes nearest the centre that
  // correlates; InputError naming why none did.
  int first_seed(const std::vector<int>& order) {
    const int tries = s_.seed ? 1 : std::min<int>(20, static_cast<int>(order.size()));
    int seed = -1;
    f_.seeding = SeedReport{};
    if (s_.seed) f_.seeding.given = true, f_.seeding.given_x = s_.seed->x, f_.seeding.given_y = s_.seed->y;
    for (int t = 0; t < tries && seed < 0; ++t) {
      f_.seeding.tries = t + 1;
      if (try_seed(order[t])) seed = order[t];
    }
    if (s_.seed) f_.seeding.moved_px = std::hypot(f_.seeding.x - s_.seed->x, f_.seeding.y - s_.seed->y);
    if (seed < 0) {
      std::ostringstream m;
      m << "PIV: the seed subset does not correlate at ";
      if (s_.seed)
        m << "(" << s_.seed->x << ", " << s_.seed->y << ")";
      else
        m << "any of the " << tries << " nodes nearest the centre";
      m << ": " << reasons_.text(s_.max_iterations)
        << "; give another seed, a larger search_radius or an initial guess";
      throw InputError(m.str());
    }
    return seed;
  }

  // Batches of up to kBatch subsets, the best of the queue, are solved in parallel (OpenMP), then
  // their neighbours are queued in batch order: the result does not depend on the thread count.
  void propagate(int from) {
    done_[from] = 1;
    push_neighbours(from);
    while (!q_.empty()) {
      batch_.clear();
      while (!q_.empty() && static_cast<int>(batch_.size()) < kBatch) {
        const Item it = q_.top();
        q_.pop();
        if (done_[it.node]) continue;
        done_[it.node] = 1;
        batch_.push_back(it);
      }
#pragma omp parallel for schedule(dynamic, 4)
      for (std::size_t b = 0; b < batch_.size(); ++b) {
        Subset& sub = f_.subsets[batch_[b].node];
        const Subset& p = f_.subsets[batch_[b].parent];
        const double dx = sub.x - p.x, dy = sub.y - p.y;
        sub.u = p.u + p.ux * dx + p.uy * dy;
        sub.v = p.v + p.vx * dx + p.vy * dy;
        sub.ux = p.ux, sub.uy = p.uy, sub.vx = p.vx, sub.vy = p.vy;
        solve_subset(F_, G_, sub, s_);
      }
      for (const Item& it : batch_)
        if (f_.subsets[it.node].valid()) push_neighbours(it.node);
    }
  }

  // Islands: subsets the propagation never reached (cut off from the seed by a band that does not
  // correlate, e.g. where the soil over a trapdoor shears) get seeds of their own, as GeoPIV-RG's
  // multiple seeds do. Each unreached subset is tried once as a seed, in order of its guess's ZNCC
  // (a sequence's previous frame; else nearest the first seed first); a seed that takes is
  // propagated from before the next is tried. At most one extra solve per subset; deterministic.
  void islands(int seed) {
    std::vector<int> unreached;
    for (std::size_t k = 0; k < f_.subsets.size(); ++k)
      if (!done_[k]) unreached.push_back(static_cast<int>(k));
    const auto rank = [&](int k) {
      return use_guess_ && guess_[k].flag == Flag::Valid
                 ? 2.0 + guess_[k].zncc
                 : -std::hypot(f_.subsets[k].x - f_.subsets[seed].x, f_.subsets[k].y - f_.subsets[seed].y);
    };
    std::stable_sort(unreached.begin(), unreached.end(), [&](int a, int b) { return rank(a) > rank(b); });
    for (const int k : unreached) {
      if (done_[k]) continue;         // reached from an earlier island's seed
      if (try_seed(k)) propagate(k);  // a failed try stays open to the propagation of a later seed
    }
  }

 private:
  struct Item {
    double cc;
    int node, parent;
    bool operator<(const Item& o) const { return cc < o.cc; }
  };
  static constexpr int kBatch = 64;

  void push_neighbours(int k) {
    const int n = node_of_[k], i = n % f_.nx, j = n / f_.nx;
    const int di[] = {1, -1, 0, 0}, dj[] = {0, 0, 1, -1};
    for (int d = 0; d < 4; ++d) {
      const int ii = i + di[d], jj = j + dj[d];
      if (ii < 0 || jj < 0 || ii >= f_.nx || jj >= f_.ny) continue;
      const int m = f_.node[static_cast<std::size_t>(jj) * f_.nx + ii];
      if (m >= 0 && !done_[m]) q_.push({f_.subsets[k].zncc, m, k});
    }
  }

  const BSplineImage& F_;
  const Image& def_;
  const BSplineImage& G_;
  PivField& f_;
  const PivSettings& s_;
  bool use_guess_;
  const std::vector<Subset> guess_;
  SeedRejections reasons_;
  std::vector<char> done_;
  std::vector<int> node_of_;
  std::priority_queue<Item> q_;
  std::vector<Item> batch_;
};

}  // namespace

PivField correlate(const Image& ref, const BSplineImage& F, const Image& def, const BSplineImage& G, PivField f,
                   const PivSettings& s, bool use_guess) {
  (void)ref;
  check_correlation_settings(def, G, s);
  Guided rg(F, def, G, f, s, use_guess);
  const std::vector<int> order = seed_order(f, s, def);
  const int seed = rg.first_seed(order);
  {
    const float* v;
    const double *gx, *gy;
    F.pixel_arrays(v, gx, gy);  // the reference's pixel gradients, computed here with all threads
  }
  rg.propagate(seed);
  rg.islands(seed);
  return f;
}

}  // namespace demcal::piv
