// SPDX-License-Identifier: GPL-3.0-or-later
// A staged calibration's uncertainty carried from stage to stage, and the joint fit of the stages'
// angles at once (issue 28 item 2; the paper's section 3.1: mu_s from a material without rolling
// resistance, then mu_r at that mu_s from the sand's angle).
//
// Carried uncertainty. A later stage fits x (e.g. mu_r) to its angle with an earlier stage's answer
// p (e.g. mu_s) held; its own interval [x_lo, x_hi] (calib/root_fit.hpp) counts its own noise only.
// The earlier stage's interval [p_lo, p_hi] moves the later root: the later test is run again at
// p = p_lo and p = p_hi with x held at the later stage's final point and the final point's seeds
// (the same packings: common random numbers, so the per-seed differences are nearly free of the
// packing noise). With y_ref,k the later angle of seed k at (p, x_ref) and y_end,k at (p_end, x_ref),
// the later stage's line (slope b = dA / dx) moves by mean_k(y_end,k - y_ref,k), and its root by
//     D_end = -mean_k(y_end,k - y_ref,k) / b,
// standard error  se_end^2 = (sd_k(y_end,k - y_ref,k) / b)^2 / n + (D_end se_b / b)^2.
// That is stage 2 run at both ends of stage 1's interval, one secant step from the answer each
// (linear in x, not in p: a plateau in p is seen as it is). p's part of the later interval, below and
// above the answer:
//     down_p = sqrt(max(0, -D_lo, -D_hi)^2 + (t se)^2),  up_p = sqrt(max(0, D_lo, D_hi)^2 + (t se)^2),
// se the larger end's, t Student's (n - 1). Independent parts add in quadrature:
//     x - lo = sqrt((x - x_lo)^2 + sum_p down_p^2),  hi - x = sqrt((x_hi - x)^2 + sum_p up_p^2),
// each a 95 % half-width of a sum of independent, near-normal errors when p's interval is a 95 % one.
// Where the earlier stage did not identify p (its angle on a plateau), [p_lo, p_hi] is the range of
// p that fits its angle, and the carried part is what that whole range does to x.
//
// Joint fit. Each stage's angle as a linear model of the parameters near the answer, fitted by
// ordinary least squares to every seed point (columns that do not vary are left out: an angle
// measured at mu_r = 0 is a line in mu_s), A_j(p) = c_j . (1, p), with the covariance of c_j and its
// residual variance. The joint answer solves A_j(p) = T_j for both angles at once; its confidence
// region (level c) is
//     Q(p) = sum_j (A_j(p) - T_j)^2 / (var A_j(p) + s_Tj^2) <= 2 F_c(2, nu),
// s_Tj the target's standard error (with the lab realisation's part, calib/root_fit.hpp), nu the
// smaller residual degrees of freedom: the two-parameter analogue of Fieller's inverse prediction.
// The region's extent along each axis is the joint interval of that parameter (simultaneous, so
// wider than the one-at-a-time intervals).
#pragma once
#include <array>
#include <string>
#include <utility>
#include <vector>

namespace demcal::calib {

// One earlier stage's parameter as the later stage sees it.
struct CarryEnds {
  std::string name;
  double value = 0.0, lo = 0.0, hi = 0.0;  // the earlier answer and its (total) interval
  bool identified = true;                  // false: [lo, hi] is the range that fits (a plateau)
  // the later stage's angle per seed, paired (the same seeds in the same order): at (value, x_ref),
  // at (lo, x_ref) and at (hi, x_ref)
  std::vector<double> ref, at_lo, at_hi;
};

struct Carried {
  std::string name;
  double value = 0.0, lo = 0.0, hi = 0.0;
  bool identified = true;
  int pairs = 0;
  double shift_lo = 0.0, shift_hi = 0.0;        // D_lo, D_hi: the later root with p at lo / hi, less x
  double shift_lo_se = 0.0, shift_hi_se = 0.0;  // their standard errors
  double dA_dp = 0.0, dA_dp_se = 0.0;           // the later angle's secant slope in p over [lo, hi]
  double dx_dp = 0.0;                           // (D_hi - D_lo) / (hi - lo)
  double down = 0.0, up = 0.0;                  // p's part of the interval below / above x
};

struct ChainedRoot {
  bool ok = false;
  double value = 0.0, lo = 0.0, hi = 0.0;  // the answer and its total interval (clipped to the range)
  double own_lo = 0.0, own_hi = 0.0;       // the stage's own interval
  std::vector<Carried> carried;
  std::string note;  // why not ok
};

// slope, slope_se: the later stage's line, dA / dx (root_fit's slope and sqrt(var_slope)).
ChainedRoot chain_root(double value, double own_lo, double own_hi, double slope, double slope_se,
                       const std::vector<CarryEnds>& carries, double confidence, double range_lo, double range_hi);

// A seed point of an angle in two parameters.
struct PlanePoint {
  double p1 = 0.0, p2 = 0.0, y = 0.0;
};

// A_j(p) = c0 + c1 p1 + c2 p2 by ordinary least squares (a parameter that does not vary among the
// points gets c = 0 and no variance), with the target it is to meet.
struct AngleModel {
  bool ok = false;
  std::array<double, 3> c{};
  std::array<std::array<double, 3>, 3> cov{};
  double residual_sd = 0.0;
  int n = 0, dof = 0;
  double target = 0.0, target_sd = 0.0;  // T_j and s_Tj
  double at(double p1, double p2) const { return c[0] + c[1] * p1 + c[2] * p2; }
  double var_at(double p1, double p2) const;
};
AngleModel fit_angle_model(const std::vector<PlanePoint>& points, double target, double target_sd);

struct JointRegion {
  bool ok = false;
  double p1 = 0.0, p2 = 0.0;                                  // the joint answer
  double p1_lo = 0.0, p1_hi = 0.0, p2_lo = 0.0, p2_hi = 0.0;  // the region's extent (in the box)
  bool closed = false;                              // the region lies inside the box (else an extent is the box's edge)
  double threshold = 0.0;                           // 2 F_c(2, nu)
  std::vector<std::pair<double, double>> boundary;  // a closed line around the region, from the answer's rays
                                                    // (its outline where it is star-shaped about the answer)
  std::vector<std::pair<double, double>> inside;    // the points of a 60 x 60 grid over the box inside it
  std::string note;
};
// box: [lo1, hi1] x [lo2, hi2], the parameters' search ranges.
JointRegion joint_region(const AngleModel& a, const AngleModel& b, double confidence, double lo1, double hi1,
                         double lo2, double hi2);

}  // namespace demcal::calib
