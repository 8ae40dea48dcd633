#include "experiments/lifting_cylinder/lifting_cylinder.hpp"

#include <cmath>

#include "core/error.hpp"
#include "sim/insertion.hpp"
#include "sim/simulation.hpp"

namespace demcal::experiments {

namespace {

double top_of(const World& w) {
  double z = 0;
  for (std::size_t i = 0; i < w.particles.size(); ++i) z = std::max(z, w.particles.x[i].z + w.particles.radius[i]);
  return z;
}

}  // namespace

LiftingCylinderResult run_lifting_cylinder(const LiftingCylinderSpec& s, const StageProgress& progress) {
  if (!(s.diameter > 0 && s.fill_height > 0 && s.scale > 0 && s.d_min > 0 && s.d_max >= s.d_min && s.lift_speed > 0))
    throw InputError("lifting cylinder: diameter, fill_height, scale, d_min <= d_max and lift_speed must be > 0");
  const double R = 0.5 * s.diameter, dmax = s.d_max * s.scale, dmin = s.d_min * s.scale;
  if (s.diameter < 4 * dmax)
    throw InputError("lifting cylinder: diameter " + std::to_string(s.diameter) + " m is less than 4 of the largest scaled particles");
  const double wall_length = 2.5 * s.fill_height + 2 * dmax;  // the loose fill before settling is taller

  Simulation sim;
  Domain d;
  const double reach = R + 3.0 * s.fill_height + 0.02;  // room for the pile to spread
  d.lo = {-reach, -reach, -0.005};
  d.hi = {reach, reach, wall_length + 4 * s.fill_height};
  sim.set_domain(d);
  Settings st;
  st.threads = s.threads;
  sim.set_settings(st);
  sim.mutable_world().rng.seed(s.seed);
  const int sand = sim.add_material({"sand", s.youngs_modulus, s.poisson_ratio, s.density});
  const int wall = sim.add_material({"wall", s.youngs_modulus, s.poisson_ratio, s.density});
  sim.set_interaction(sand, sand, {s.restitution, s.friction, s.rolling_friction, true});
  sim.set_interaction(sand, wall, {s.restitution, s.wall_friction, s.wall_rolling_friction, true});
  sim.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, wall));
  const int cyl = sim.add_wall(make_cylinder("cylinder", {0, 0, 0}, {0, 0, 1}, R, wall_length, wall));

  auto report_every = [&](const std::string& stage) {
    sim.clear_observers();
    if (progress) {
      const int every = std::max(1, static_cast<int>(std::lround(0.05 / sim.time_step())));
      sim.add_observer(every, [&progress, stage](const World& w) { progress(stage, w); });
    }
  };

  // fill: random insertion into the cylinder, sized to give the fill height when settled.
  InsertSpec in;
  in.material = "sand";
  in.sizes = {dmin, dmax, {}, {}};
  in.region.shape = RegionShape::Cylinder;
  in.region.center = {0, 0, 0};
  in.region.radius = R;
  in.region.lo.z = 0.0;
  in.region.hi.z = wall_length - dmax;
  in.solid_volume = s.fill_solid_fraction * M_PI * R * R * s.fill_height;
  insert_particles(sim, in);

  // settle, strike off at the fill height (the lab fills to a depth), settle again
  report_every("settle");
  auto settled = [&](const World& w) { return rms_speed(w) < s.settle_rest_speed; };
  sim.run_for(0.05);
  sim.run_until(settled, s.max_settle_time);
  const double H = s.fill_height;
  sim.remove_particles([H](const World& ww, int i) { return ww.particles.x[i].z > H; });
  sim.run_until(settled, s.max_settle_time);
  LiftingCylinderResult out;
  out.settled_fill_height = top_of(sim.world());
  if (out.settled_fill_height < 0.9 * H)
    throw InputError("lifting cylinder: the settled fill reaches only " + std::to_string(out.settled_fill_height) +
                     " m of the asked " + std::to_string(H) + " m; raise fill_solid_fraction");

  // lift: until the rim is one largest diameter above the fill top, then the cylinder is removed.
  report_every("lift");
  World& w = sim.mutable_world();
  w.walls[cyl].motion = {{0, 0, s.lift_speed}, w.time, kNever};
  sim.walls_changed();
  sim.run_for((out.settled_fill_height + dmax) / s.lift_speed);
  sim.mutable_world().walls[cyl].remove_time = sim.world().time;
  sim.walls_changed();

  // rest
  report_every("rest");
  out.came_to_rest = sim.run_until([&](const World& ww) { return rms_speed(ww) < s.rest_speed; }, s.max_rest_time);
  sim.clear_observers();

  measure::AngleOfReposeOptions o;
  o.axis_point = {0, 0, 0};
  out.aor = measure::angle_of_repose({sim.world().particles.x, sim.world().particles.radius}, o);
  out.particles = sim.world().particles.size();
  out.simulated_time = sim.world().time;
  out.particle_steps = sim.phase_times().particle_steps;
  out.stepping_seconds = sim.phase_times().stepping;
  return out;
}

}  // namespace demcal::experiments
