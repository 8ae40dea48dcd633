// SPDX-License-Identifier: GPL-3.0-or-later
// Global sensitivity analysis over named, bounded parameters: the designs (which points to
// simulate) and the estimators (what the responses at those points say). The simulations
// themselves run elsewhere (calib/batch), so a design can be evaluated on many cores or ranks.
//
// Parameters are sampled on the unit cube and mapped to [lo, hi], linearly or (log = true, for
// Young's modulus and the like) geometrically.
//
// Morris elementary effects (Morris 1991; mu* of Campolongo, Cariboni & Saltelli 2007):
//   r trajectories of k + 1 points on a p-level grid; each step moves one parameter by
//   Delta = p / (2 (p - 1)) of its range, so EE_i = (y(x + Delta e_i) - y(x)) / Delta is the change
//   of the response over the full range of parameter i. Reported per parameter: mu (mean EE),
//   mu* (mean |EE|), sigma (standard deviation of EE: non-linearity or interaction), with a
//   bootstrap interval of mu* over the trajectories. Cost: r (k + 1) simulations.
//
// Sobol indices by Saltelli sampling (Saltelli et al. 2010): the two N x k matrices A and B are
//   the two halves of a 2k-dimensional Sobol sequence (GSL's gsl_qrng_sobol, its first point, the
//   origin, skipped; k <= 20), and AB_i is A with column i from B. Estimators, with V the variance
//   of f over A and B together:
//     first order  S_i  = mean(f(B) (f(AB_i) - f(A))) / V          (Saltelli 2010, eq. b)
//     total        ST_i = mean((f(A) - f(AB_i))^2) / (2 V)           (Jansen 1999)
//   with percentile bootstrap intervals over the N rows. Cost: N (k + 2) simulations.
//
// Quadratic response surface: y ~ b0 + sum b_i u_i + sum_{i<=j} b_ij u_i u_j on the unit cube, by
//   least squares over any evaluated points; its leave-one-out error (exact, from the hat matrix)
//   says how far to trust it, and its Sobol indices are then computed by Saltelli sampling on the
//   surface itself (no simulations).
#pragma once
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace demcal::calib {

struct SensitivityParameter {
  std::string name;
  double lo = 0.0, hi = 1.0;
  bool log = false;  // map the unit interval geometrically (lo > 0)
  double from_unit(double u) const;
  double to_unit(double x) const;
};

// Throws InputError naming the parameter for bad bounds.
void validate(const std::vector<SensitivityParameter>& params);

struct Interval {
  double lo = 0.0, hi = 0.0;
};

// ---- Morris ----
struct MorrisDesign {
  int trajectories = 0, levels = 0;
  double delta = 0.0;                     // step on the unit scale
  std::vector<std::vector<double>> unit;  // r (k + 1) points, trajectory by trajectory
  std::vector<int> moved;                 // for point j > 0 of a trajectory: which parameter moved (-1 at its start)
};
MorrisDesign morris_design(std::size_t k, int trajectories, int levels, std::uint64_t seed);

struct MorrisIndex {
  double mu = 0.0, mu_star = 0.0, sigma = 0.0;
  Interval mu_star_ci;  // bootstrap percentile interval (confidence level as asked)
  int effects = 0;      // elementary effects used (trajectories with both points valid)
};
// y: one response per design point (NaN = failed; the effects that need it are dropped).
std::vector<MorrisIndex> morris_indices(const MorrisDesign& d, std::size_t k, const std::vector<double>& y,
                                        int bootstrap, double confidence, std::uint64_t seed);

// Replicate noise of Morris (issue 25): with K seeds per design point, an elementary effect is
// also measured per seed, EE_t^(s) = (y_s(b) - y_s(a)) / Delta, so its noise is that of the mean of
// K per-seed effects: sd_t = sd_s(EE_t^(s)) / (c4(K) sqrt(K)), c4 the small-sample bias of the
// sample sd (the seeds are the same at both points, so
// common random numbers are accounted for). Where parameter i has no effect, EE_t ~ N(0, sd_t^2)
// and mu* = mean_t |EE_t| has the expectation noise_mu_star = sqrt(2 / pi) mean_t sd_t;
// noise_threshold is its `confidence` quantile by Monte Carlo (`draws` draws). An input whose mu*
// exceeds the threshold is distinguishable from the replicate noise; one below is not (its effect
// may be zero). NaN (and not distinguishable) where fewer than 2 seeds ran at a trajectory's points.
struct MorrisNoise {
  double noise_mu_star = NAN, noise_threshold = NAN;
  bool distinguishable = false;
  int effects = 0;  // trajectories with per-seed effects from >= 2 seeds
};
// per_seed[j]: design point j's response per seed (NaN = that seed failed), the seeds in the same
// order at every point.
std::vector<MorrisNoise> morris_noise(const MorrisDesign& d, std::size_t k,
                                      const std::vector<std::vector<double>>& per_seed,
                                      const std::vector<MorrisIndex>& indices, double confidence, std::uint64_t seed,
                                      int draws = 20000);

// ---- Sobol / Saltelli ----
struct SaltelliDesign {
  std::size_t n = 0, k = 0;
  // Rows: A (n), B (n), then AB_1 (n), ..., AB_k (n): n (k + 2) points on the unit cube.
  std::vector<std::vector<double>> unit;
};
SaltelliDesign saltelli_design(std::size_t k, std::size_t n);

struct SobolIndex {
  double first = 0.0, total = 0.0;
  Interval first_ci, total_ci;
};
struct SobolResult {
  std::vector<SobolIndex> indices;
  double variance = 0.0, mean = 0.0;
  std::size_t rows_used = 0;  // rows of A/B whose k + 2 points all succeeded
};
SobolResult sobol_indices(const SaltelliDesign& d, const std::vector<double>& y, int bootstrap, double confidence,
                          std::uint64_t seed);
// Replicate noise of the Sobol indices: each point's mean response carries the noise variance
// se_j^2 = s_j^2 / K_j of its K_j seeds; Jansen's ST_i = mean((f(A) - f(AB_i))^2) / (2 V) then reads
// mean(se^2) / V for an input without effect. That share is the noise floor: an ST_i whose
// interval lies above it is distinguishable from the noise; S_i (Saltelli) has no such offset, so
// an S_i is distinguishable where its interval excludes 0. NaN where no point has 2 seeds. With
// the same seeds at every point (common random numbers) the two noises correlate and the true
// floor is lower: this one errs on the side of "not distinguishable".
double sobol_noise_floor(const std::vector<std::vector<double>>& per_seed, double variance);

// ---- quadratic response surface ----
struct QuadraticSurface {
  std::size_t k = 0;
  std::vector<double> coef;  // 1, u_1..u_k, then u_i u_j for i <= j (row-major)
  double loo_rmse = 0.0;     // leave-one-out root-mean-square error (response units)
  double q2 = 0.0;           // 1 - PRESS / sum (y - mean)^2
  double fit_rmse = 0.0;
  std::size_t points = 0;
  double operator()(const std::vector<double>& unit) const;
};
// Needs at least (k + 1)(k + 2) / 2 + 1 finite points (InputError otherwise).
QuadraticSurface fit_quadratic(const std::vector<std::vector<double>>& unit, const std::vector<double>& y);

// Sobol indices of a cheap function by Saltelli sampling with n rows (no bootstrap).
SobolResult sobol_of_function(std::size_t k, std::size_t n, const std::function<double(const std::vector<double>&)>& f);

}  // namespace demcal::calib
