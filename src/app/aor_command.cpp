// `demcal aor <checkpoint.h5>`: the angle of repose of a pile (src/measure/angle_of_repose.hpp)
// from a run's checkpoint, by the three estimators, with their spread.
#include <cstdio>

#include "app/commands.hpp"
#include "io/checkpoint.hpp"
#include "measure/angle_of_repose.hpp"

namespace demcal::app {

int aor_command(const AorOptions& o) {
  const World w = io::read_checkpoint(o.checkpoint);
  measure::PileParticles pile{w.particles.x, w.particles.radius};
  measure::AngleOfReposeOptions opt;
  opt.axis_point = {o.axis[0], o.axis[1], o.axis[2]};
  opt.sectors = o.sectors;
  opt.band_lo = o.band_lo;
  opt.band_hi = o.band_hi;
  const measure::AngleOfRepose a = measure::angle_of_repose(pile, opt);
  std::printf("pile: %zu particles, height %.2f mm, radius %.2f mm (t = %.4g s)\n", pile.x.size(), 1e3 * a.pile_height,
              1e3 * a.pile_radius, w.time);
  std::printf(
      "angle of repose, surface profile:    %.2f deg (sd %.2f over %d sectors, flank band %.0f-%.0f %% of the "
      "height)\n",
      a.profile.mean_deg, a.profile.spread_deg, a.profile.samples, 100 * o.band_lo, 100 * o.band_hi);
  std::printf("angle of repose, centre-of-mass cone: %.2f deg\n", a.cone.mean_deg);
  std::printf("angle of repose, side silhouette:     %.2f deg (sd %.2f over %d flanks)\n", a.silhouette.mean_deg,
              a.silhouette.spread_deg, a.silhouette.samples);
  return 0;
}

}  // namespace demcal::app
