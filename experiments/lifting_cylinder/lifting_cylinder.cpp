// SPDX-License-Identifier: GPL-3.0-or-later
#include "experiments/lifting_cylinder/lifting_cylinder.hpp"

#include <cmath>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "sim/insertion.hpp"
#include "sim/simulation.hpp"
#include "version.hpp"

namespace demcal::experiments {

namespace {

double top_of(const World& w) {
  double z = 0;
  for (std::size_t i = 0; i < w.particles.size(); ++i) z = std::max(z, w.particles.x[i].z + w.particles.radius[i]);
  return z;
}

void validate(const LiftingCylinderSpec& s) {
  if (!(s.diameter > 0 && s.fill_height > 0 && s.scale > 0 && s.d_min > 0 && s.d_max >= s.d_min && s.lift_speed > 0))
    throw InputError("lifting cylinder: diameter, fill_height, scale, d_min <= d_max and lift_speed must be > 0");
  if (s.diameter < 4 * s.d_max * s.scale)
    throw InputError("lifting cylinder: diameter " + std::to_string(s.diameter) +
                     " m is less than 4 of the largest scaled particles (" + std::to_string(s.d_max * s.scale) + " m)");
  for (double mu : {s.prep_friction, s.prep_rolling_friction, s.wall_friction, s.wall_rolling_friction})
    if (!std::isnan(mu) && !(mu >= 0))
      throw InputError(
          "lifting cylinder: prep_friction, prep_rolling_friction, wall_friction and wall_rolling_friction must be "
          ">= 0 (or unset)");
}

double prep_mu(const LiftingCylinderSpec& s) { return std::isnan(s.prep_friction) ? s.friction : s.prep_friction; }
double prep_mu_r(const LiftingCylinderSpec& s) {
  return std::isnan(s.prep_rolling_friction) ? s.rolling_friction : s.prep_rolling_friction;
}
// The walls' friction while the fill settles and from the lift on (NaN: the grains' own then).
double settle_wall_mu(const LiftingCylinderSpec& s) {
  return std::isnan(s.wall_friction) ? prep_mu(s) : s.wall_friction;
}
double settle_wall_mu_r(const LiftingCylinderSpec& s) {
  return std::isnan(s.wall_rolling_friction) ? prep_mu_r(s) : s.wall_rolling_friction;
}
double test_wall_mu(const LiftingCylinderSpec& s) { return std::isnan(s.wall_friction) ? s.friction : s.wall_friction; }
double test_wall_mu_r(const LiftingCylinderSpec& s) {
  return std::isnan(s.wall_rolling_friction) ? s.rolling_friction : s.wall_rolling_friction;
}

constexpr MaterialId kSand{0}, kWall{1};  // the scene's materials (grains; floor and cylinder)
constexpr WallId kCylinder{1};            // the scene's walls: the floor is 0

void report_every(Simulation& sim, const StageProgress& progress, const std::string& stage) {
  sim.clear_observers();
  if (progress) {
    const int every = std::max(1, static_cast<int>(std::lround(0.05 / sim.time_step())));
    sim.add_observer(every, [&progress, stage](const World& w) { progress(stage, w); });
  }
}

}  // namespace

const FieldTable<LiftingCylinderSpec>& lifting_cylinder_fields() {
  using S = LiftingCylinderSpec;
  const Range mu = non_negative(10.0);  // friction coefficients
  static const FieldTable<S> t(
      "lifting-cylinder", "'{}' is not a lifting-cylinder input",
      {field("diameter", &S::diameter, "m", positive(10), "inner diameter D of the cylinder"),
       field("fill_height", &S::fill_height, "m", positive(10), "height H of the settled fill"),
       field("scale", &S::scale, "-", positive(1000), "particle scaling factor S"),
       field("d_min", &S::d_min, "m", positive(1), "smallest grain diameter before scaling"),
       field("d_max", &S::d_max, "m", positive(1), "largest grain diameter before scaling"),
       field("lift_speed", &S::lift_speed, "m/s", closed(1e-4, 10), "speed of the lifted cylinder"),
       field("fill_solid_fraction", &S::fill_solid_fraction, "-", positive(1.8),
             "inserted solid / (pi R^2 H); the insertion region is 2.5 H tall"),
       field("settle_rest_speed", &S::settle_rest_speed, "m/s", positive(10), "rms speed that ends settling"),
       field("rest_speed", &S::rest_speed, "m/s", positive(10), "rms speed of a pile at rest"),
       field("max_settle_time", &S::max_settle_time, "s", closed(0.01, 1e4), "longest settling stage"),
       field("max_rest_time", &S::max_rest_time, "s", closed(0.01, 1e4), "longest run of the pile to rest"),
       field("rayleigh_fraction", &S::rayleigh_fraction, "-", closed(0.01, 0.5),
             "time step as a fraction of the smallest grain's Rayleigh time (every stage)"),
       field("youngs_modulus", &S::youngs_modulus, "Pa", closed(1e3, 1e13), "Young's modulus of the grains"),
       field("poisson_ratio", &S::poisson_ratio, "-", half_open(0, 0.5), "Poisson's ratio of the grains"),
       field("density", &S::density, "kg/m^3", closed(1.0, 1e5), "grain density"),
       field("restitution", &S::restitution, "-", {0.05, 1, true, false}, "coefficient of restitution"),
       field("friction", &S::friction, "-", mu, "grain-grain sliding friction"),
       field("rolling_friction", &S::rolling_friction, "-", mu, "grain-grain rolling friction"),
       field("wall_friction", &S::wall_friction, "-", mu, "grain-cylinder and grain-floor sliding friction"),
       field("wall_rolling_friction", &S::wall_rolling_friction, "-", mu,
             "grain-cylinder and grain-floor rolling friction"),
       field("prep_friction", &S::prep_friction, "-", mu, "grain-grain sliding friction while the fill settles"),
       field("prep_rolling_friction", &S::prep_rolling_friction, "-", mu,
             "grain-grain rolling friction while the fill settles")});
  return t;
}

std::string wall_protocol(const LiftingCylinderSpec& s) {
  std::ostringstream o;
  o << "floor and cylinder: sliding friction ";
  if (std::isnan(s.wall_friction))
    o << "the grains' own";
  else
    o << s.wall_friction;
  o << ", rolling friction ";
  if (std::isnan(s.wall_rolling_friction))
    o << "the grains' own";
  else
    o << s.wall_rolling_friction;
  if (std::isnan(s.wall_friction) || std::isnan(s.wall_rolling_friction))
    o << " (the preparation friction while the fill settles, the candidate's from the lift on)";
  return o.str();
}

std::string packing_key(const LiftingCylinderSpec& s) {
  std::ostringstream k;
  k.precision(17);
  k << "test = lifting_cylinder\ncode_version = " << DEMCAL_VERSION << "\ndiameter = " << s.diameter
    << "\nfill_height = " << s.fill_height << "\nscale = " << s.scale << "\nd_min = " << s.d_min
    << "\nd_max = " << s.d_max << "\nfill_solid_fraction = " << s.fill_solid_fraction
    << "\nsettle_rest_speed = " << s.settle_rest_speed << "\nmax_settle_time = " << s.max_settle_time
    << "\nrayleigh_fraction = " << s.rayleigh_fraction << "\nyoungs_modulus = " << s.youngs_modulus
    << "\npoisson_ratio = " << s.poisson_ratio << "\ndensity = " << s.density << "\nrestitution = " << s.restitution
    << "\nsettle_friction = " << prep_mu(s) << "\nsettle_rolling_friction = " << prep_mu_r(s)
    << "\nwall_friction = " << settle_wall_mu(s) << "\nwall_rolling_friction = " << settle_wall_mu_r(s)
    << "\nseed = " << s.seed << "\nthreads = " << s.threads << "\ncontact_model = " << s.contact_model << "\n";
  return k.str();
}

World prepare_packing(const LiftingCylinderSpec& s, const StageProgress& progress) {
  validate(s);
  const double R = 0.5 * s.diameter, dmax = s.d_max * s.scale, dmin = s.d_min * s.scale;
  const double wall_length = 2.5 * s.fill_height + 2 * dmax;  // the loose fill before settling is taller

  Simulation sim;
  Domain d;
  const double reach = R + 3.0 * s.fill_height + 0.02;  // room for the pile to spread
  d.lo = {-reach, -reach, -0.005};
  d.hi = {reach, reach, wall_length + 4 * s.fill_height};
  sim.set_domain(d);
  Settings st;
  st.threads = s.threads;
  st.rayleigh_fraction = s.rayleigh_fraction;
  sim.set_settings(st);
  sim.mutable_world().rng.seed(s.seed);
  sim.set_contact_model(s.contact_model);
  const MaterialId sand = sim.add_material({"sand", s.youngs_modulus, s.poisson_ratio, s.density});
  const MaterialId wall = sim.add_material({"wall", s.youngs_modulus, s.poisson_ratio, s.density});
  sim.set_interaction(sand, sand,
                      {.restitution = s.restitution, .friction = prep_mu(s), .rolling_friction = prep_mu_r(s)});
  sim.set_interaction(
      sand, wall,
      {.restitution = s.restitution, .friction = settle_wall_mu(s), .rolling_friction = settle_wall_mu_r(s)});
  sim.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, wall.index));
  if (sim.add_wall(make_cylinder("cylinder", {0, 0, 0}, {0, 0, 1}, R, wall_length, wall.index)) != kCylinder)
    throw SimulationError("lifting cylinder: the cylinder is not wall 1", 0);

  // fill: random insertion into the cylinder, more than the fill height holds when settled.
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
  report_every(sim, progress, "settle");
  auto settled = [&](const World& w) { return rms_speed(w) < s.settle_rest_speed; };
  sim.run_for(0.05);
  sim.run_until(settled, s.max_settle_time);
  const double H = s.fill_height;
  sim.remove_particles([H](const World& ww, int i) { return ww.particles.x[i].z > H; });
  sim.run_until(settled, s.max_settle_time);
  const double top = top_of(sim.world());
  if (top < 0.9 * H)
    throw InputError("lifting cylinder: the settled fill reaches only " + std::to_string(top) + " m of the asked " +
                     std::to_string(H) + " m; raise fill_solid_fraction");
  sim.clear_observers();
  return sim.world();
}

LiftingCylinderResult run_from_packing(const LiftingCylinderSpec& s, World packing, const StageProgress& progress) {
  validate(s);
  const double R = 0.5 * s.diameter, dmax = s.d_max * s.scale;
  Simulation sim(std::move(packing));
  Settings st = sim.world().settings;
  st.threads = s.threads;
  if (st.rayleigh_fraction != s.rayleigh_fraction) {  // a packing made with another time step
    st.rayleigh_fraction = s.rayleigh_fraction;
    st.dt = 0.0;
    sim.reset_time_step();
  }
  sim.set_settings(st);
  LiftingCylinderResult out;
  out.settled_fill_height = top_of(sim.world());

  // the test's friction; a packing settled with other friction re-equilibrates in the cylinder first
  sim.set_contact_model(s.contact_model);
  sim.set_interaction(kSand, kSand,
                      {.restitution = s.restitution, .friction = s.friction, .rolling_friction = s.rolling_friction});
  sim.set_interaction(
      kSand, kWall, {.restitution = s.restitution, .friction = test_wall_mu(s), .rolling_friction = test_wall_mu_r(s)});
  if (prep_mu(s) != s.friction || prep_mu_r(s) != s.rolling_friction || settle_wall_mu(s) != test_wall_mu(s) ||
      settle_wall_mu_r(s) != test_wall_mu_r(s)) {
    report_every(sim, progress, "settle");
    sim.run_until([&](const World& w) { return rms_speed(w) < s.settle_rest_speed; }, s.max_settle_time);
  }

  // lift: until the rim is half a largest diameter above the highest grain inside the cylinder's
  // radius, or above the settled fill; then the cylinder is removed.
  report_every(sim, progress, "lift");
  const double rim0 = sim.world().walls[kCylinder.index].point.z, t_lift = sim.world().time;
  sim.move_wall(kCylinder, {0, 0, s.lift_speed}, t_lift, kNever);
  auto rim_clear = [&](const World& ww) {
    const double rim = rim0 + s.lift_speed * (ww.time - t_lift);
    if (rim > out.settled_fill_height + 0.5 * dmax) return true;
    double top = 0;
    for (std::size_t i = 0; i < ww.particles.size(); ++i) {
      const Vec3& x = ww.particles.x[i];
      if (x.x * x.x + x.y * x.y < R * R) top = std::max(top, x.z + ww.particles.radius[i]);
    }
    return rim > top + 0.5 * dmax;
  };
  sim.run_until(rim_clear, (out.settled_fill_height + dmax) / s.lift_speed);
  out.lift_end_time = sim.world().time;
  sim.remove_wall_at(kCylinder, sim.world().time);

  // rest, the silhouette angle sampled as the pile comes to rest
  measure::AngleOfReposeOptions o;
  o.axis_point = {0, 0, 0};
  const double t_removed = sim.world().time;
  const auto sample = [&](const World& ww) {  // at k * kRestSampleInterval after the removal
    if (ww.time + 0.5 * ww.dt < t_removed + static_cast<double>(out.rest_aor_deg.size()) * kRestSampleInterval) return;
    out.rest_aor_deg.push_back(measure::angle_of_repose({ww.particles.x, ww.particles.radius}, o).silhouette.mean_deg);
  };
  sample(sim.world());
  report_every(sim, progress, "rest");
  sim.add_observer(1, sample);
  out.came_to_rest = sim.run_until([&](const World& ww) { return rms_speed(ww) < s.rest_speed; }, s.max_rest_time);
  sim.clear_observers();

  out.aor = measure::angle_of_repose({sim.world().particles.x, sim.world().particles.radius}, o);
  out.particles = sim.world().particles.size();
  out.simulated_time = sim.world().time;
  out.particle_steps = sim.phase_times().particle_steps;
  out.stepping_seconds = sim.phase_times().stepping;
  out.final_state = sim.world();
  return out;
}

void LiftingCylinderExperiment::set_option(const std::string& name, const std::string& value) {
  if (name != "contact_model") return Experiment::set_option(name, value);
  find_contact_model(value)  // known, and runs with what the test gives (no spring stiffness)
      .check({.restitution = spec_.restitution, .friction = spec_.friction, .rolling_friction = spec_.rolling_friction},
             "contact model " + value + " (the lifting-cylinder test gives no spring stiffness)");
  spec_.contact_model = value;
}

std::vector<std::string> LiftingCylinderExperiment::measurement_names() const {
  return {"aor_silhouette_deg",        "aor_profile_deg",        "aor_cone_deg",
          "aor_silhouette_spread_deg", "aor_profile_spread_deg", "pile_height_m",
          "settled_fill_height_m",     "lift_end_time_s",        "particles"};
}

measure::Measurements LiftingCylinderExperiment::run(World packing, const StageProgress& progress) const {
  LiftingCylinderResult r = run_from_packing(spec_, std::move(packing), progress);
  measure::Measurements m;
  m.scalars = {{"aor_silhouette_deg", r.aor.silhouette.mean_deg},
               {"aor_profile_deg", r.aor.profile.mean_deg},
               {"aor_cone_deg", r.aor.cone.mean_deg},
               {"aor_silhouette_spread_deg", r.aor.silhouette.spread_deg},
               {"aor_profile_spread_deg", r.aor.profile.spread_deg},
               {"pile_height_m", r.aor.pile_height},
               {"settled_fill_height_m", r.settled_fill_height},
               {"lift_end_time_s", r.lift_end_time},
               {"particles", static_cast<double>(r.particles)}};
  for (std::size_t k = 0; k < r.rest_aor_deg.size(); ++k)
    m.scalars["rest_aor_deg." + std::to_string(k)] = r.rest_aor_deg[k];
  if (!r.came_to_rest) m.invalid = "the pile was still moving at max_rest_time (raise it, or rest_speed)";
  m.particle_steps = r.particle_steps;
  m.stepping_seconds = r.stepping_seconds;
  m.final_state = r.final_state;
  m.detail = std::move(r);
  return m;
}

LiftingCylinderResult run_lifting_cylinder(const LiftingCylinderSpec& s, const StageProgress& progress) {
  return run_from_packing(s, prepare_packing(s, progress), progress);
}

}  // namespace demcal::experiments
