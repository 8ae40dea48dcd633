// SPDX-License-Identifier: GPL-3.0-or-later
// The bridge from a calibration's reduced test to the lab's cylinder (issue 15 item 5, issue 28
// item 1): the fitted value p_fit runs at several cylinder diameters D; the angle is a straight line
// in x = d_mean / D (a finite-size correction linear in the grain-to-cylinder ratio), fitted by
// ordinary least squares to every seed's angle:  AoR(x) = A + B x.
// The size moves the angle by Delta = B (x_lab - x_fit), so the parameter that gives the target at
// the lab's size is  p_lab = p_fit - Delta / s,  s = d AoR / d p at the fit's size (the root fit's
// slope). Its standard error has two kinds of part (issue 28):
//   - what the simulations control: the fit's own interval without the lab pile (root_fit's sim_lo /
//     sim_hi), Delta's (|x_lab - x_fit| sd B) and the slope's:
//         se_sim^2 = se_fit_sim^2 + (se_Delta / s)^2 + (Delta se_s / s^2)^2;
//     more seeds at any size, or a size nearer the lab's, shrink it;
//   - the lab's own realisation: its one pile at D_lab scatters about the ensemble mean like one
//     simulated seed there does: se_pile = sigma / |s|, sigma the line's seed-level residual sd (pooled
//     over the sizes; where the spread shrinks with the size, an upper estimate at the lab's);
//     no simulation shrinks it.
// The 95 % half-widths are 1.96 se_sim and 1.96 sqrt(se_sim^2 + se_pile^2) (the total).
//
// planned_sim_half: what se_sim would be with m more seeds at x (the residual variance as it is
// estimated now, the fit's part unchanged): the bridge adds seeds where this falls most per second
// of computing (engine/size_bridge_run.hpp).
#pragma once
#include <string>
#include <vector>

#include "calib/root_fit.hpp"

namespace demcal::calib {

struct BridgeFit {
  bool ok = false;
  SeedLine line;
  double x_fit = 0.0, x_lab = 0.0;
  double aor_lab = 0.0, band_lab = 0.0;  // the line at x_lab and its 95 % band
  double delta = 0.0, se_delta = 0.0;    // the size's shift of the angle, deg
  double value_lab = 0.0;                // p_lab (clipped to the range)
  double se_fit_sim = 0.0, se_sim = 0.0, se_pile = 0.0;
  double sim_half = 0.0, total_half = 0.0;
  double sim_lo = 0.0, sim_hi = 0.0, lo = 0.0, hi = 0.0;  // p_lab -+ the half-widths, clipped
  bool identified = false;                                // a finite interval inside the range
  std::string note;
};

// at: x = d_mean / D and every seed's angle at p_fit; fit: the root fit at the fit's size (x_fit).
BridgeFit bridge_fit(const std::vector<SeedPoints>& at, const RootFit& fit, double value, double x_fit, double x_lab,
                     double range_lo, double range_hi);

double planned_sim_half(const std::vector<SeedPoints>& at, const RootFit& fit, double x_fit, double x_lab, double x_new,
                        int more_seeds);

}  // namespace demcal::calib
