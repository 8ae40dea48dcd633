// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal aor <checkpoint.h5>`: the angle of repose of a pile (src/measure/angle_of_repose.hpp)
// from a run's checkpoint, by the three estimators, with their spread.
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/report.hpp"
#include "engine/runner.hpp"
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "measure/angle_of_repose.hpp"
#include "piv/pile_photo.hpp"

namespace demcal::engine {

int run_aor(const AorOptions& o) {
  const World w = io::read_checkpoint(o.checkpoint);
  measure::PileParticles pile{w.particles.x, w.particles.radius};
  measure::AngleOfReposeOptions opt;
  opt.axis_point = {o.axis[0], o.axis[1], o.axis[2]};
  opt.sectors = o.sectors;
  opt.band_lo = o.band_lo;
  opt.band_hi = o.band_hi;
  const measure::AngleOfRepose a = measure::angle_of_repose(pile, opt);
  // A pile's flanks slope down and away from its axis: every estimator gives an angle in (0, 90)
  // deg, and the silhouette's flanks agree on a slope: their mean is more than 3 standard errors
  // above 0 (a pile at mu_r = 0.02, 6 deg over 8 flanks of sd 1.6, is 11). Anything else (a column
  // still in its cylinder, a flat layer, a sinkhole box; issue 30 item 12: -40 deg was printed with
  // exit status 0) is no pile around this axis.
  const auto is_angle = [](double deg) { return std::isfinite(deg) && deg > 0 && deg < 90; };
  const double flank_se = a.silhouette.samples > 1 ? a.silhouette.spread_deg / std::sqrt(a.silhouette.samples) : NAN;
  if (pile.x.empty() || !is_angle(a.silhouette.mean_deg) || !is_angle(a.cone.mean_deg) ||
      !is_angle(a.profile.mean_deg) || !(a.silhouette.mean_deg > 3 * flank_se)) {
    char b[400];
    std::snprintf(
        b, sizeof b,
        "%s: no pile found around the axis point (%g, %g, %g): %zu particles; the estimators give %.2f "
        "(silhouette), %.2f (cone), %.2f (profile) deg, where a pile's flanks give angles between 0 and 90 "
        "deg (a checkpoint taken after the rest stage of a lifting-cylinder run; --axis for a pile elsewhere)",
        o.checkpoint.c_str(), o.axis[0], o.axis[1], o.axis[2], pile.x.size(), a.silhouette.mean_deg, a.cone.mean_deg,
        a.profile.mean_deg);
    throw InputError(b);
  }
  report::printf("pile: %zu particles, height %.2f mm, radius %.2f mm (t = %.4g s)\n", pile.x.size(),
                 1e3 * a.pile_height, 1e3 * a.pile_radius, w.time);
  report::printf(
      "angle of repose, surface profile:    %.2f deg (sd %.2f over %d sectors, flank band %.0f-%.0f %% of the "
      "height)\n",
      a.profile.mean_deg, a.profile.spread_deg, a.profile.samples, 100 * o.band_lo, 100 * o.band_hi);
  report::printf("angle of repose, centre-of-mass cone: %.2f deg\n", a.cone.mean_deg);
  report::printf("angle of repose, side silhouette:     %.2f deg (sd %.2f over %d flanks)\n", a.silhouette.mean_deg,
                 a.silhouette.spread_deg, a.silhouette.samples);
  if (!o.photo.empty()) {  // the camera looks along y; x and z relative to the axis and the floor
    std::vector<double> x, z;
    for (const Vec3& p : pile.x) x.push_back(p.x - opt.axis_point.x), z.push_back(p.z - opt.axis_point.z);
    piv::PhotoRender r;
    r.tilt_deg = o.photo_tilt;
    const piv::RenderedPhoto rp = piv::render_pile_photo(o.photo, x, z, pile.radius, r);
    double view0 = 0;
    int n = 0;
    for (const auto& f : a.silhouette_flanks)
      if (f.view_angle == 0.0) view0 += std::atan(std::fabs(f.slope)) * 180 / M_PI, ++n;
    report::printf(
        "synthetic photo %s: %d x %d px; [photo] m_per_px = %g, floor_line = [%.1f, %.1f, %.1f, %.1f]; the "
        "silhouette seen by this camera (along y): %.2f deg\n",
        o.photo.c_str(), rp.width, rp.height, rp.m_per_px, rp.floor_line[0], rp.floor_line[1], rp.floor_line[2],
        rp.floor_line[3], n ? view0 / n : NAN);
  }
  return 0;
}

}  // namespace demcal::engine
