// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/sensitivity.hpp"

#include <gsl/gsl_qrng.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "core/error.hpp"

namespace demcal::calib {

namespace {

struct Rng {
  explicit Rng(std::uint64_t seed) : r(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free) {
    gsl_rng_set(r.get(), static_cast<unsigned long>(seed));
  }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(gsl_rng_uniform_int(r.get(), n)); }
  double normal() { return gsl_ran_ugaussian(r.get()); }
  std::unique_ptr<gsl_rng, void (*)(gsl_rng*)> r;
};

Interval percentile(std::vector<double> v, double confidence) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {NAN, NAN};
  std::sort(v.begin(), v.end());
  const double a = 0.5 * (1.0 - confidence);
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const double f = pos - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
  };
  return {at(a), at(1.0 - a)};
}

}  // namespace

double SensitivityParameter::from_unit(double u) const { return log ? lo * std::pow(hi / lo, u) : lo + u * (hi - lo); }

double SensitivityParameter::to_unit(double x) const {
  return log ? std::log(x / lo) / std::log(hi / lo) : (x - lo) / (hi - lo);
}

void validate(const std::vector<SensitivityParameter>& params) {
  if (params.empty()) throw InputError("sensitivity: name at least one parameter");
  for (const auto& p : params) {
    if (!(p.lo < p.hi)) throw InputError("sensitivity parameter '" + p.name + "': hi must be greater than lo");
    if (p.log && !(p.lo > 0)) throw InputError("sensitivity parameter '" + p.name + "': log = true needs lo > 0");
  }
}

MorrisDesign morris_design(std::size_t k, int trajectories, int levels, std::uint64_t seed) {
  if (k < 1) throw InputError("Morris design: no parameters");
  if (trajectories < 2)
    throw InputError("Morris design: trajectories must be >= 2 (got " + std::to_string(trajectories) + ")");
  if (levels < 2 || levels % 2)
    throw InputError("Morris design: levels must be even and >= 2 (got " + std::to_string(levels) + ")");
  MorrisDesign d;
  d.trajectories = trajectories;
  d.levels = levels;
  d.delta = levels / (2.0 * (levels - 1));
  Rng rng(seed);
  for (int t = 0; t < trajectories; ++t) {
    // base on the grid l / (p - 1); levels below p/2 step up by Delta, the others down: every
    // level has exactly one direction that stays in [0, 1]
    std::vector<double> x(k);
    std::vector<double> dir(k);
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t l = rng.below(static_cast<std::size_t>(levels));
      x[i] = static_cast<double>(l) / (levels - 1);
      dir[i] = l < static_cast<std::size_t>(levels / 2) ? 1.0 : -1.0;
    }
    std::vector<std::size_t> order(k);
    std::iota(order.begin(), order.end(), 0);
    for (std::size_t i = k; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);  // Fisher-Yates
    d.unit.push_back(x);
    d.moved.push_back(-1);
    for (std::size_t i : order) {
      x[i] += dir[i] * d.delta;
      x[i] = std::clamp(x[i], 0.0, 1.0);  // rounding only
      d.unit.push_back(x);
      d.moved.push_back(static_cast<int>(i));
    }
  }
  return d;
}

std::vector<MorrisIndex> morris_indices(const MorrisDesign& d, std::size_t k, const std::vector<double>& y,
                                        int bootstrap, double confidence, std::uint64_t seed) {
  if (y.size() != d.unit.size())
    throw InputError("Morris: " + std::to_string(y.size()) + " responses for " + std::to_string(d.unit.size()) +
                     " points");
  // ee[i][t]: effect of parameter i in trajectory t (NaN if a point failed)
  std::vector<std::vector<double>> ee(k, std::vector<double>(static_cast<std::size_t>(d.trajectories), NAN));
  for (int t = 0; t < d.trajectories; ++t) {
    const std::size_t s = static_cast<std::size_t>(t) * (k + 1);
    for (std::size_t j = 1; j <= k; ++j) {
      const int i = d.moved[s + j];
      const double dx = d.unit[s + j][i] - d.unit[s + j - 1][i];
      ee[i][t] = (y[s + j] - y[s + j - 1]) / dx;
    }
  }
  const auto stats = [](const std::vector<double>& e, MorrisIndex& m) {
    double sum = 0, sabs = 0;
    int n = 0;
    for (double v : e)
      if (std::isfinite(v)) sum += v, sabs += std::fabs(v), ++n;
    m.effects = n;
    m.mu = n ? sum / n : NAN;
    m.mu_star = n ? sabs / n : NAN;
    double ss = 0;
    for (double v : e)
      if (std::isfinite(v)) ss += (v - m.mu) * (v - m.mu);
    m.sigma = n > 1 ? std::sqrt(ss / (n - 1)) : NAN;
  };
  std::vector<MorrisIndex> out(k);
  Rng rng(seed);
  for (std::size_t i = 0; i < k; ++i) {
    stats(ee[i], out[i]);
    std::vector<double> boot;
    for (int b = 0; b < bootstrap; ++b) {
      std::vector<double> e(ee[i].size());
      for (auto& v : e) v = ee[i][rng.below(ee[i].size())];
      MorrisIndex m;
      stats(e, m);
      boot.push_back(m.mu_star);
    }
    out[i].mu_star_ci = bootstrap > 0 ? percentile(boot, confidence) : Interval{NAN, NAN};
  }
  return out;
}

std::vector<MorrisNoise> morris_noise(const MorrisDesign& d, std::size_t k,
                                      const std::vector<std::vector<double>>& per_seed,
                                      const std::vector<MorrisIndex>& indices, double confidence, std::uint64_t seed,
                                      int draws) {
  if (per_seed.size() != d.unit.size() || indices.size() != k)
    throw InputError("Morris noise: " + std::to_string(per_seed.size()) + " points of per-seed responses for " +
                     std::to_string(d.unit.size()) + " design points");
  // sd[i][t]: the noise of parameter i's effect in trajectory t
  std::vector<std::vector<double>> sd(k);
  for (int t = 0; t < d.trajectories; ++t) {
    const std::size_t s = static_cast<std::size_t>(t) * (k + 1);
    for (std::size_t j = 1; j <= k; ++j) {
      const int i = d.moved[s + j];
      const double dx = d.unit[s + j][i] - d.unit[s + j - 1][i];
      const auto& a = per_seed[s + j - 1];
      const auto& b = per_seed[s + j];
      std::vector<double> ee;
      for (std::size_t q = 0; q < std::min(a.size(), b.size()); ++q)
        if (std::isfinite(a[q]) && std::isfinite(b[q])) ee.push_back((b[q] - a[q]) / dx);
      if (ee.size() < 2) continue;
      double m = 0, ss = 0;
      for (double v : ee) m += v;
      m /= static_cast<double>(ee.size());
      for (double v : ee) ss += (v - m) * (v - m);
      // s / c4(n): the sample sd is biased low for few seeds (c4 = 0.80 at n = 2, 0.92 at 4)
      const double n_s = static_cast<double>(ee.size());
      const double c4 = std::sqrt(2.0 / (n_s - 1)) * std::exp(std::lgamma(n_s / 2) - std::lgamma((n_s - 1) / 2));
      sd[i].push_back(std::sqrt(ss / (n_s - 1)) / c4 / std::sqrt(n_s));
    }
  }
  std::vector<MorrisNoise> out(k);
  Rng rng(seed);
  for (std::size_t i = 0; i < k; ++i) {
    MorrisNoise& n = out[i];
    n.effects = static_cast<int>(sd[i].size());
    if (sd[i].empty()) continue;
    double mean_sd = 0;
    for (double v : sd[i]) mean_sd += v;
    n.noise_mu_star = std::sqrt(2.0 / M_PI) * mean_sd / static_cast<double>(sd[i].size());
    std::vector<double> null(static_cast<std::size_t>(draws));
    for (auto& v : null) {
      double sum = 0;
      for (double s_t : sd[i]) sum += std::fabs(s_t * rng.normal());
      v = sum / static_cast<double>(sd[i].size());
    }
    std::sort(null.begin(), null.end());
    n.noise_threshold = null[std::min(null.size() - 1, static_cast<std::size_t>(confidence * null.size()))];
    n.distinguishable = indices[i].mu_star > n.noise_threshold;
  }
  return out;
}

double sobol_noise_floor(const std::vector<std::vector<double>>& per_seed, double variance) {
  double sum = 0;
  int points = 0;
  for (const auto& v : per_seed) {
    double m = 0, ss = 0;
    int n = 0;
    for (double x : v)
      if (std::isfinite(x)) m += x, ++n;
    if (n < 2) continue;
    m /= n;
    for (double x : v)
      if (std::isfinite(x)) ss += (x - m) * (x - m);
    sum += ss / (n - 1) / n, ++points;
  }
  return points ? sum / points / variance : NAN;
}

SaltelliDesign saltelli_design(std::size_t k, std::size_t n) {
  if (k < 1 || 2 * k > 40)
    throw InputError("Saltelli design: 1 to 20 parameters (GSL's Sobol sequence has at most 40 dimensions)");
  if (n < 2) throw InputError("Saltelli design: samples must be >= 2");
  std::unique_ptr<gsl_qrng, void (*)(gsl_qrng*)> q(gsl_qrng_alloc(gsl_qrng_sobol, static_cast<unsigned>(2 * k)),
                                                   gsl_qrng_free);
  std::vector<double> v(2 * k);
  gsl_qrng_get(q.get(), v.data());  // the origin
  SaltelliDesign d;
  d.n = n, d.k = k;
  std::vector<std::vector<double>> A(n), B(n);
  for (std::size_t r = 0; r < n; ++r) {
    gsl_qrng_get(q.get(), v.data());
    A[r].assign(v.begin(), v.begin() + static_cast<long>(k));
    B[r].assign(v.begin() + static_cast<long>(k), v.end());
  }
  d.unit = A;
  d.unit.insert(d.unit.end(), B.begin(), B.end());
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t r = 0; r < n; ++r) {
      std::vector<double> ab = A[r];
      ab[i] = B[r][i];
      d.unit.push_back(ab);
    }
  return d;
}

namespace {

// Indices from the rows listed (repeats allowed: the bootstrap).
SobolResult sobol_from_rows(const SaltelliDesign& d, const std::vector<double>& y,
                            const std::vector<std::size_t>& rows) {
  const std::size_t n = d.n, k = d.k;
  SobolResult r;
  r.indices.resize(k);
  r.rows_used = rows.size();
  if (rows.size() < 2) {
    for (auto& s : r.indices) s.first = s.total = NAN;
    r.variance = r.mean = NAN;
    return r;
  }
  double sum = 0, sum2 = 0;
  for (std::size_t row : rows) {
    sum += y[row] + y[n + row];
    sum2 += y[row] * y[row] + y[n + row] * y[n + row];
  }
  const double m = 2.0 * static_cast<double>(rows.size());
  r.mean = sum / m;
  r.variance = (sum2 - sum * sum / m) / (m - 1);
  for (std::size_t i = 0; i < k; ++i) {
    double s1 = 0, st = 0;
    for (std::size_t row : rows) {
      const double fa = y[row], fb = y[n + row], fab = y[(2 + i) * n + row];
      s1 += fb * (fab - fa);
      st += (fa - fab) * (fa - fab);
    }
    r.indices[i].first = s1 / static_cast<double>(rows.size()) / r.variance;
    r.indices[i].total = st / (2.0 * static_cast<double>(rows.size())) / r.variance;
  }
  return r;
}

}  // namespace

SobolResult sobol_indices(const SaltelliDesign& d, const std::vector<double>& y, int bootstrap, double confidence,
                          std::uint64_t seed) {
  if (y.size() != d.unit.size())
    throw InputError("Sobol: " + std::to_string(y.size()) + " responses for " + std::to_string(d.unit.size()) +
                     " points");
  std::vector<std::size_t> rows;
  for (std::size_t row = 0; row < d.n; ++row) {
    bool ok = std::isfinite(y[row]) && std::isfinite(y[d.n + row]);
    for (std::size_t i = 0; i < d.k; ++i) ok = ok && std::isfinite(y[(2 + i) * d.n + row]);
    if (ok) rows.push_back(row);
  }
  SobolResult r = sobol_from_rows(d, y, rows);
  if (bootstrap > 0 && rows.size() >= 2) {
    Rng rng(seed);
    std::vector<std::vector<double>> f(d.k), t(d.k);
    for (int b = 0; b < bootstrap; ++b) {
      std::vector<std::size_t> pick(rows.size());
      for (auto& p : pick) p = rows[rng.below(rows.size())];
      const SobolResult s = sobol_from_rows(d, y, pick);
      for (std::size_t i = 0; i < d.k; ++i) f[i].push_back(s.indices[i].first), t[i].push_back(s.indices[i].total);
    }
    for (std::size_t i = 0; i < d.k; ++i) {
      r.indices[i].first_ci = percentile(f[i], confidence);
      r.indices[i].total_ci = percentile(t[i], confidence);
    }
  } else {
    for (auto& s : r.indices) s.first_ci = s.total_ci = {NAN, NAN};
  }
  return r;
}

namespace {

std::vector<double> quadratic_basis(const std::vector<double>& u) {
  std::vector<double> b{1.0};
  b.insert(b.end(), u.begin(), u.end());
  for (std::size_t i = 0; i < u.size(); ++i)
    for (std::size_t j = i; j < u.size(); ++j) b.push_back(u[i] * u[j]);
  return b;
}

}  // namespace

double QuadraticSurface::operator()(const std::vector<double>& unit) const {
  const std::vector<double> b = quadratic_basis(unit);
  double y = 0;
  for (std::size_t t = 0; t < b.size(); ++t) y += coef[t] * b[t];
  return y;
}

QuadraticSurface fit_quadratic(const std::vector<std::vector<double>>& unit, const std::vector<double>& y) {
  if (unit.empty()) throw InputError("response surface: no points");
  const std::size_t k = unit.front().size();
  const std::size_t terms = (k + 1) * (k + 2) / 2;
  std::vector<std::size_t> ok;
  for (std::size_t i = 0; i < y.size(); ++i)
    if (std::isfinite(y[i])) ok.push_back(i);
  if (ok.size() < terms + 1)
    throw InputError("response surface: a quadratic in " + std::to_string(k) + " parameters has " +
                     std::to_string(terms) + " coefficients and needs at least " + std::to_string(terms + 1) +
                     " successful points (have " + std::to_string(ok.size()) + ")");
  Eigen::MatrixXd X(static_cast<long>(ok.size()), static_cast<long>(terms));
  Eigen::VectorXd Y(static_cast<long>(ok.size()));
  for (std::size_t r = 0; r < ok.size(); ++r) {
    const std::vector<double> b = quadratic_basis(unit[ok[r]]);
    for (std::size_t t = 0; t < terms; ++t) X(static_cast<long>(r), static_cast<long>(t)) = b[t];
    Y(static_cast<long>(r)) = y[ok[r]];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < static_cast<long>(terms))
    throw InputError("response surface: the points do not determine a quadratic (rank " + std::to_string(qr.rank()) +
                     " of " + std::to_string(terms) + "); use more levels or points");
  const Eigen::VectorXd c = qr.solve(Y);
  QuadraticSurface s;
  s.k = k;
  s.points = ok.size();
  s.coef.assign(c.data(), c.data() + c.size());
  // leave-one-out residuals e_i / (1 - h_ii), h = diag of the hat matrix (thin Q of X, row norms)
  const Eigen::HouseholderQR<Eigen::MatrixXd> hq(X);
  const Eigen::MatrixXd Q = hq.householderQ() * Eigen::MatrixXd::Identity(X.rows(), X.cols());
  const Eigen::VectorXd res = Y - X * c;
  const double mean = Y.mean();
  double press = 0, ss = 0, rss = 0;
  for (long r = 0; r < X.rows(); ++r) {
    const double h = Q.row(r).squaredNorm();
    const double e = h < 1.0 - 1e-10 ? res(r) / (1.0 - h) : INFINITY;
    press += e * e;
    rss += res(r) * res(r);
    ss += (Y(r) - mean) * (Y(r) - mean);
  }
  s.loo_rmse = std::sqrt(press / X.rows());
  s.fit_rmse = std::sqrt(rss / X.rows());
  s.q2 = ss > 0 ? 1.0 - press / ss : NAN;
  return s;
}

SobolResult sobol_of_function(std::size_t k, std::size_t n,
                              const std::function<double(const std::vector<double>&)>& f) {
  const SaltelliDesign d = saltelli_design(k, n);
  std::vector<double> y(d.unit.size());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = f(d.unit[i]);
  return sobol_indices(d, y, 0, 0.95, 0);
}

}  // namespace demcal::calib
