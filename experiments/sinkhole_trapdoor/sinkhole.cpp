// SPDX-License-Identifier: GPL-3.0-or-later
#include "experiments/sinkhole_trapdoor/sinkhole.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "measure/contact_stats.hpp"
#include "sim/contacts.hpp"
#include "sim/insertion.hpp"
#include "sim/simulation.hpp"
#include "version.hpp"

namespace demcal::experiments {

namespace {

constexpr MaterialId kSand{0}, kFace{1}, kBox{2};  // the scene's materials: grains, the acrylic faces, the box

}  // namespace

void validate_spec(const SinkholeSpec& s) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("sinkhole: " + what);
  };
  need(s.width > 0 && s.soil_height > 0 && s.gate_width > 0, "width, soil_height and gate_width must be > 0");
  need(s.gate_width < s.width, "gate_width must be less than the box width");
  need(s.scale > 0 && s.d_min > 0 && s.d_max >= s.d_min, "need scale > 0 and 0 < d_min <= d_max");
  need(s.thickness_factor >= 1.0, "thickness_factor must be >= 1 (the slab must hold the largest grain)");
  need(s.soil_height >= 4 * s.dmax(), "soil_height must be at least 4 of the largest scaled grains");
  need(s.layer_height > 0, "layer_height must be > 0");
  need(s.fill_solid_fraction > 0 && s.fill_solid_fraction < 0.75, "fill_solid_fraction must lie in (0, 0.75)");
  need(s.insert_solid_fraction > 0 && s.insert_solid_fraction <= 0.35, "insert_solid_fraction must lie in (0, 0.35]");
  need(s.compaction == "none" || s.compaction == "plate" || s.compaction == "tap",
       "compaction must be \"none\", \"plate\" or \"tap\" (got \"" + s.compaction + "\")");
  need(s.compaction_pressure > 0 && s.compaction_speed > 0, "compaction_pressure and compaction_speed must be > 0");
  need(s.tap_count >= 0 && s.tap_count == std::floor(s.tap_count) && s.tap_count <= 1e6,
       "tap_count must be a whole number in [0, 1e6]");
  need(s.tap_from_layer >= 1 && s.tap_from_layer == std::floor(s.tap_from_layer),
       "tap_from_layer must be a whole number >= 1");
  need(s.tap_intensity >= 0 && s.tap_frequency > 0 && s.tap_rest >= 0,
       "tap_intensity and tap_rest must be >= 0, tap_frequency > 0");
  for (double mu : {s.friction, s.rolling_friction, s.prep_friction, s.prep_rolling_friction, s.face_friction,
                    s.face_rolling_friction, s.box_friction, s.box_rolling_friction})
    need(mu >= 0, "friction coefficients must be >= 0");
  need(s.threshold > 0 && s.observe_interval > 0 && s.subset > 0 && s.spacing > 0,
       "threshold, observe_interval, subset and spacing must be > 0");
  need(s.max_drain_time > 0 && s.after_open >= 0 && s.stop_after_tc >= 0,
       "max_drain_time must be > 0, after_open and stop_after_tc >= 0");
  need(s.void_clearance >= 0, "void_clearance must be >= 0");
}

namespace {

double top_of(const World& w) {
  double z = 0;
  for (std::size_t i = 0; i < w.particles.size(); ++i) z = std::max(z, w.particles.x[i].z + w.particles.radius[i]);
  return z;
}

void report_every(Simulation& sim, const StageProgress& progress, const std::string& stage) {
  sim.clear_observers();
  if (progress) {
    const int every = std::max(1, static_cast<int>(std::lround(0.02 / sim.time_step())));
    sim.add_observer(every, [&progress, stage](const World& w) { progress(stage, w); });
  }
}

void set_friction(Simulation& sim, const SinkholeSpec& s, double mu, double mu_r) {
  sim.set_interaction(kSand, kSand, {.restitution = s.restitution, .friction = mu, .rolling_friction = mu_r});
  sim.set_interaction(
      kSand, kFace,
      {.restitution = s.restitution, .friction = s.face_friction, .rolling_friction = s.face_rolling_friction});
  sim.set_interaction(
      kSand, kBox,
      {.restitution = s.restitution, .friction = s.box_friction, .rolling_friction = s.box_rolling_friction});
}

bool settle(Simulation& sim, const SinkholeSpec& s, double min_time = 0.02) {
  const double t0 = sim.world().time;
  return sim.run_until([&](const World& w) { return w.time - t0 >= min_time && rms_speed(w) < s.settle_rest_speed; },
                       s.max_settle_time);
}

// Total normal force the particles exert on wall k (N).
double wall_load(const World& w, int k) {
  double f = 0;
  for (const ContactRecord& c : collect_contacts(w))
    if (c.id_j == -1 - k) f += c.normal_force;
  return f;
}

// Presses a plate down onto the current top until it carries p x (plan area), holds it briefly,
// then takes it away and lets the layer settle.
void compact_with_plate(Simulation& sim, const SinkholeSpec& s, double plan_area, double t) {
  World& w = sim.mutable_world();
  const double top = top_of(w);
  Wall plate = make_plane("compaction plate", {0, 0.5 * t, top + 0.25 * s.dmax()}, {0, 0, -1}, kBox.index);
  plate.motion = {{0, 0, -s.compaction_speed}, w.time, kNever};
  const WallId k = sim.add_wall(plate);
  const double target = s.compaction_pressure * plan_area;
  const double max_travel = 0.25 * s.layer_height + s.dmax();
  sim.run_until([&](const World& ww) { return wall_load(ww, k.index) >= target; }, max_travel / s.compaction_speed, 20);
  sim.stop_wall_at(k, sim.world().time);  // hold
  sim.run_for(0.02);
  sim.remove_wall_at(k, sim.world().time);
  settle(sim, s);
}

// Taps the box: tap_count times one cycle of a vertical shake of peak acceleration tap_intensity x g
// at tap_frequency (Simulation::shake_box), each followed by tap_rest s at rest; then settles.
void tap(Simulation& sim, const SinkholeSpec& s) {
  const double w = 2.0 * 3.14159265358979323846 * s.tap_frequency;
  const double amplitude = s.tap_intensity * norm(sim.world().settings.gravity) / (w * w);
  for (int k = 0; k < static_cast<int>(s.tap_count); ++k) {
    sim.shake_box({0, 0, amplitude}, s.tap_frequency, sim.world().time, 1);
    sim.run_for(1.0 / s.tap_frequency + s.tap_rest);
  }
  settle(sim, s);
}

// Positions wrapped into the domain along periodic axes, with an image copy for a sphere that
// crosses a periodic boundary (so a box spanning the period counts it whole).
void wrapped_spheres(const World& w, std::vector<Vec3>& x, std::vector<double>& r) {
  x.clear(), r.clear();
  const Domain& d = w.domain;
  for (std::size_t i = 0; i < w.particles.size(); ++i) {
    Vec3 p = w.particles.x[i];
    const double ri = w.particles.radius[i];
    for (int a = 0; a < 3; ++a)
      if (d.periodic[a]) {
        const double L = d.length(a);
        p[a] = d.lo[a] + std::fmod(std::fmod(p[a] - d.lo[a], L) + L, L);
      }
    x.push_back(p), r.push_back(ri);
    for (int a = 0; a < 3; ++a)
      if (d.periodic[a]) {
        const double L = d.length(a);
        if (p[a] - ri < d.lo[a]) {
          Vec3 q = p;
          q[a] += L;
          x.push_back(q), r.push_back(ri);
        }
        if (p[a] + ri > d.hi[a]) {
          Vec3 q = p;
          q[a] -= L;
          x.push_back(q), r.push_back(ri);
        }
      }
  }
}

}  // namespace

const FieldTable<SinkholeSpec>& sinkhole_fields() {
  using S = SinkholeSpec;
  const Range mu = non_negative(10.0);
  static const FieldTable<S> t(
      "sinkhole", "unknown sinkhole parameter '{}'",
      {field("width", &S::width, "m", positive(10), "box width W"),
       field("soil_height", &S::soil_height, "m", positive(10), "soil height D_t above the gate"),
       field("gate_width", &S::gate_width, "m", positive(10), "gate width B"),
       field("thickness_factor", &S::thickness_factor, "-", positive(1000), "slab thickness / largest scaled diameter"),
       field("scale", &S::scale, "-", positive(1000), "particle scaling factor S"),
       field("d_min", &S::d_min, "m", positive(1), "smallest grain diameter before scaling"),
       field("d_max", &S::d_max, "m", positive(1), "largest grain diameter before scaling"),
       field("youngs_modulus", &S::youngs_modulus, "Pa", closed(1e3, 1e13), "Young's modulus of the grains"),
       field("poisson_ratio", &S::poisson_ratio, "-", half_open(0, 0.5), "Poisson's ratio of the grains"),
       field("density", &S::density, "kg/m^3", closed(1.0, 1e5), "grain density"),
       field("restitution", &S::restitution, "-", {0.05, 1, true, false}, "coefficient of restitution"),
       field("friction", &S::friction, "-", mu, "grain-grain sliding friction"),
       field("rolling_friction", &S::rolling_friction, "-", mu, "grain-grain rolling friction"),
       field("face_friction", &S::face_friction, "-", mu, "grain-acrylic sliding friction (front and back)"),
       field("face_rolling_friction", &S::face_rolling_friction, "-", mu, "grain-acrylic rolling friction"),
       field("box_friction", &S::box_friction, "-", mu, "grain-side wall and grain-floor sliding friction"),
       field("box_rolling_friction", &S::box_rolling_friction, "-", mu, "grain-side wall and floor rolling friction"),
       field("prep_friction", &S::prep_friction, "-", mu, "grain-grain sliding friction while settling"),
       field("prep_rolling_friction", &S::prep_rolling_friction, "-", mu,
             "grain-grain rolling friction while settling"),
       field("layer_height", &S::layer_height, "m", positive(10), "thickness of each placed layer"),
       field("fill_solid_fraction", &S::fill_solid_fraction, "-", positive(1),
             "solid inserted per layer / layer volume"),
       field("insert_solid_fraction", &S::insert_solid_fraction, "-", positive(0.74),
             "solid fraction of the random insertion region"),
       field("compaction_pressure", &S::compaction_pressure, "Pa", non_negative(1e9), "pressure of the top plate"),
       field("compaction_speed", &S::compaction_speed, "m/s", positive(100), "approach speed of the top plate"),
       field("tap_intensity", &S::tap_intensity, "-", non_negative(100), "a tap's peak box acceleration / g"),
       field("tap_frequency", &S::tap_frequency, "Hz", positive(1e5), "frequency of a tap's one-cycle shake"),
       field("tap_count", &S::tap_count, "-", non_negative(1e6), "taps per layer (a whole number)"),
       field("tap_rest", &S::tap_rest, "s", non_negative(1e3), "rest after each tap"),
       field("tap_from_layer", &S::tap_from_layer, "-", positive(1e6),
             "first layer tapped (a whole number; 1: every layer)"),
       field("settle_rest_speed", &S::settle_rest_speed, "m/s", positive(10), "rms speed that ends a settling stage"),
       field("max_settle_time", &S::max_settle_time, "s", positive(1e4), "longest settling stage"),
       field("void_clearance", &S::void_clearance, "-", non_negative(1e3),
             "core region's clearance from walls and surface / largest diameter"),
       field("void_clearance_y", &S::void_clearance_y, "-", non_negative(1e3),
             "core region's clearance from the faces / largest diameter"),
       field("max_drain_time", &S::max_drain_time, "s", positive(1e4), "longest drainage after the gate opened"),
       field("after_open", &S::after_open, "s", non_negative(1e4), "run on after the channel opened"),
       field("stop_after_tc", &S::stop_after_tc, "-", non_negative(1e6), "stop at T = t / T_c = this (0: off)"),
       field("threshold", &S::threshold, "m", positive(1), "settlement marking the critical stage"),
       field("observe_interval", &S::observe_interval, "s", positive(1e3), "time between observations"),
       field("subset", &S::subset, "m", positive(10), "PIV subset (gathering window) size"),
       field("spacing", &S::spacing, "m", positive(10), "grid spacing"),
       field("network_interval", &S::network_interval, "s", positive(1e4), "time between kept contact networks"),
       field("front_gap", &S::front_gap, "-", non_negative(100), "front layer: gap to the face / smallest diameter")});
  return t;
}

std::string packing_key(const SinkholeSpec& s, double column_width) {
  std::ostringstream k;
  k.precision(17);
  k << "test = sinkhole_trapdoor\ncode_version = " << DEMCAL_VERSION << "\ncolumn_width = " << column_width
    << "\nperiodic_y = " << s.periodic_y << "\ncompaction = " << s.compaction << "\n";
  // everything but the drainage and measurement inputs
  for (const auto& f : sinkhole_fields().fields()) {
    const std::string& n = f.info.name;
    if (n == "max_drain_time" || n == "after_open" || n == "stop_after_tc" || n == "threshold" ||
        n == "observe_interval" || n == "subset" || n == "spacing" || n == "front_gap" || n == "void_clearance" ||
        n == "void_clearance_y" || n == "network_interval")
      continue;
    k << n << " = " << s.*f.member << "\n";
  }
  k << "seed = " << s.seed << "\nthreads = " << s.threads << "\n";
  return k.str();
}

namespace {

// The preparation box: the domain (periodic in x for a fit column, in y for a periodic slab), the
// materials at the preparation friction, the walls and, under the gate, the sink.
void build_packing_box(Simulation& sim, const SinkholeSpec& s, double W, double t, double box_top, bool column) {
  const double dmax = s.dmax();
  Domain d;
  d.lo = {-0.5 * W - (column ? 0.0 : 0.001), s.periodic_y ? 0.0 : -0.001, -0.03};
  d.hi = {0.5 * W + (column ? 0.0 : 0.001), s.periodic_y ? t : t + 0.001, box_top};
  d.periodic = {column, s.periodic_y, false};
  sim.set_domain(d);
  Settings st;
  st.threads = s.threads;
  sim.set_settings(st);
  sim.mutable_world().rng.seed(s.seed);
  sim.add_material({"sand", s.youngs_modulus, s.poisson_ratio, s.density});
  sim.add_material({"acrylic", s.youngs_modulus, s.poisson_ratio, s.density});
  sim.add_material({"box", s.youngs_modulus, s.poisson_ratio, s.density});
  set_friction(sim, s, s.prep_friction, s.prep_rolling_friction);
  if (!s.periodic_y) {
    sim.add_wall(make_plane("front", {0, 0, 0}, {0, 1, 0}, kFace.index));
    sim.add_wall(make_plane("back", {0, t, 0}, {0, -1, 0}, kFace.index));
  }
  if (column) {
    sim.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, kBox.index));
  } else {
    sim.add_wall(make_plane("left", {-0.5 * W, 0, 0}, {1, 0, 0}, kBox.index));
    sim.add_wall(make_plane("right", {0.5 * W, 0, 0}, {-1, 0, 0}, kBox.index));
    Wall floor = make_plate("floor", {0, 0.5 * t, 0}, {0, 0, 1}, {1, 0, 0}, 0.5 * W, 0.5 * t + 0.001, kBox.index);
    floor.has_hole = true;
    floor.hole_center_u = 0, floor.hole_center_v = 0;
    floor.hole_half_u = 0.5 * s.gate_width, floor.hole_half_v = 0.5 * t + 0.001;
    sim.add_wall(floor);
    sim.add_sink({"below the gate", {d.lo.x, d.lo.y, d.lo.z}, {d.hi.x, d.hi.y, -2 * dmax}});
  }
}

// The fill, layer by layer, each settled (and compacted) before the next is placed.
void fill_in_layers(Simulation& sim, const SinkholeSpec& s, double W, double t, const StageProgress& progress) {
  const double H = s.soil_height, dmax = s.dmax();
  const int layers = std::max(1, static_cast<int>(std::ceil(H / s.layer_height - 1e-9)));
  double placed_to = 0.0;
  for (int k = 1; k <= layers; ++k) {
    const double z_target = std::min(H, k * s.layer_height);
    const double solid = s.fill_solid_fraction * W * t * (z_target - placed_to);
    const double base = k == 1 ? 0.0 : top_of(sim.world());
    InsertSpec in;
    in.material = "sand";
    in.sizes = {s.dmin(), s.dmax(), {}, {}};
    in.region.shape = RegionShape::Box;
    in.region.lo = {-0.5 * W, 0.0, base};
    in.region.hi = {0.5 * W, t, base + solid / (s.insert_solid_fraction * W * t) + dmax};
    in.solid_volume = solid;
    in.velocity = {0, 0, -0.1};
    insert_particles(sim, in);
    placed_to = z_target;
    const std::string name = "layer " + std::to_string(k) + "/" + std::to_string(layers);
    report_every(sim, progress, "settle " + name);
    sim.run_for(0.05);
    settle(sim, s);
    if (s.compaction == "plate") {
      report_every(sim, progress, "compact " + name);
      compact_with_plate(sim, s, W * t, t);
    } else if (s.compaction == "tap" && k >= static_cast<int>(s.tap_from_layer)) {
      report_every(sim, progress, "tap " + name);
      tap(sim, s);
    }
  }
}

}  // namespace

World prepare_packing(const SinkholeSpec& s, PackingReport* report, double column_width, const StageProgress& progress,
                      bool reequilibrate) {
  validate_spec(s);
  const bool column = column_width > 0;
  if (column && column_width < 6 * s.dmax())
    throw InputError("sinkhole: a fit column must be at least 6 largest grains wide");
  const double W = column ? column_width : s.width, t = s.thickness(), H = s.soil_height, dmax = s.dmax();
  const double box_top = H + 2.5 * s.layer_height / s.insert_solid_fraction * s.fill_solid_fraction + 4 * dmax;

  Simulation sim;
  build_packing_box(sim, s, W, t, box_top, column);
  fill_in_layers(sim, s, W, t, progress);
  // strike off at the soil height, settle
  const double top = top_of(sim.world());
  if (top < H)
    throw InputError("sinkhole: the settled layers reach only " + std::to_string(top * 1e3) + " mm of the asked " +
                     std::to_string(H * 1e3) + " mm; raise fill_solid_fraction");
  sim.remove_particles([H](const World& ww, int i) { return ww.particles.x[i].z > H; });
  report_every(sim, progress, "settle after strike-off");
  settle(sim, s);
  if (reequilibrate) {  // restore the calibrated friction and re-equilibrate
    set_friction(sim, s, s.friction, s.rolling_friction);
    report_every(sim, progress, "re-equilibrate");
    settle(sim, s);
  }
  sim.clear_observers();
  if (report) {
    *report = measure_packing(s, sim.world(), column);
    report->simulated_time = sim.world().time;
    report->particle_steps = sim.phase_times().particle_steps;
    report->stepping_seconds = sim.phase_times().stepping;
  }
  return sim.world();
}

World reequilibrate(const SinkholeSpec& s, World packing, const StageProgress& progress) {
  validate_spec(s);
  Simulation sim(std::move(packing));
  Settings st = sim.world().settings;
  st.threads = s.threads;
  sim.set_settings(st);
  set_friction(sim, s, s.friction, s.rolling_friction);
  report_every(sim, progress, "re-equilibrate");
  settle(sim, s);
  sim.clear_observers();
  return sim.world();
}

PackingReport measure_packing(const SinkholeSpec& s, const World& w, bool column) {
  PackingReport rep;
  std::vector<Vec3> x;
  std::vector<double> r;
  wrapped_spheres(w, x, r);
  const Domain& d = w.domain;
  const double dmax = s.dmax(), t = s.thickness();
  const double x_lo = column ? d.lo.x : -0.5 * s.width, x_hi = column ? d.hi.x : 0.5 * s.width;
  // mean surface height over columns one d_max wide
  const int nc = std::max(1, static_cast<int>((x_hi - x_lo) / dmax));
  std::vector<double> top(nc, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const int c = std::clamp(static_cast<int>((x[i].x - x_lo) / (x_hi - x_lo) * nc), 0, nc - 1);
    top[c] = std::max(top[c], x[i].z + r[i]);
  }
  double sum = 0;
  for (double z : top) sum += z;
  rep.surface_height = sum / nc;
  const double c = s.void_clearance * dmax;
  const double cx = column ? dmax : c;  // a periodic column has no side walls
  const double cy = s.periodic_y ? 0.0 : s.void_clearance_y * dmax;
  measure::Box3 core{{x_lo + cx, cy, c}, {x_hi - cx, t - cy, rep.surface_height - c}};
  measure::Box3 whole{{x_lo, 0.0, 0.0}, {x_hi, t, rep.surface_height}};
  if (!(core.hi.z > core.lo.z + dmax) || !(core.hi.x > core.lo.x + dmax))
    throw InputError("sinkhole: the void-ratio core region is empty; lower void_clearance");
  rep.core = measure::void_ratio(x, r, core);
  rep.whole = measure::void_ratio(x, r, whole);
  rep.particles = w.particles.size();
  return rep;
}

// --- drainage ---------------------------------------------------------------------------------

double displaced_height(const measure::DisplacementGrid& g, double half_width, double threshold) {
  double z = 0.0;
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = g.index(i, j);
      if (g.valid[k] && std::fabs(g.x(i)) <= half_width + 1e-12 && g.w[k] <= -threshold) z = std::max(z, g.z(j));
    }
  return z;
}

StageTimes detect_stages(const std::vector<SinkholeSample>& samples, const SinkholeSpec& s) {
  StageTimes st;
  for (const SinkholeSample& p : samples) {
    if (std::isnan(st.stage2) && p.z_displaced > 0.5 * s.gate_width) st.stage2 = p.t;
    if (std::isnan(st.stage3) && p.surface_settlement >= s.threshold) st.stage3 = p.t;
    if (std::isnan(st.stage4) && p.surface_centre < 2 * s.dmax()) st.stage4 = p.t;
  }
  return st;
}

namespace {

WallId gated_floor(const World& w) {
  for (std::size_t k = 0; k < w.walls.size(); ++k)
    if (w.walls[k].name == "floor" && w.walls[k].has_hole) return WallId(static_cast<int>(k));
  throw InputError("sinkhole: the packing has no gated floor (a fit column cannot be drained)");
}

// One drainage: the gate opens, and every observe_interval a sample (settlement, displaced height,
// lost mass, contact statistics), two displacement grids and now and then a contact network are taken.
class Drainage {
 public:
  Drainage(const SinkholeSpec& s, const DrainOptions& opt, Simulation& sim, const DrainResume* resume)
      : s_(s), opt_(opt), sim_(sim), floor_(gated_floor(sim.world())) {
    World& w = sim_.mutable_world();
    if (resume) {
      out_ = resume->partial;
      ds_ = resume->state;
    } else {
      out_.initial_particles = w.particles.size();
      ds_.t0 = w.time;
      ds_.lost0 = w.removed.size();
      ds_.surface_height = measure_packing(s, w).surface_height;
      for (std::size_t i = 0; i < w.particles.size(); ++i) w.particles.x_origin[i] = w.particles.x[i];
    }
    mark_grains(w.particles);
    nx_ = static_cast<int>(std::floor(s.width / s.spacing + 1e-9)) - 1;
    nz_ = static_cast<int>(std::floor(s.soil_height / s.spacing + 1e-9));
    x0_ = -0.5 * (nx_ - 1) * s.spacing, z0_ = 0.5 * s.spacing;
    if (!resume) sim_.open_hole_at(floor_, w.time);
  }

  SinkholeResult run(bool resumed) {
    sim_.clear_observers();
    const int every = std::max(1, static_cast<int>(std::lround(s_.observe_interval / sim_.time_step())));
    if (!resumed) observe(sim_.world());
    sim_.add_observer(every, [this](const World& ww) { observe(ww); });
    if (opt_.on_snapshot && opt_.snapshot_interval > 0)
      sim_.add_observer(std::max(1, static_cast<int>(std::lround(opt_.snapshot_interval / sim_.time_step()))),
                        [this](const World& ww) { opt_.on_snapshot(ww); });
    if (opt_.progress) {
      const int pe = std::max(1, static_cast<int>(std::lround(0.01 / sim_.time_step())));
      sim_.add_observer(pe, [this](const World& ww) { opt_.progress("drain", ww); });
    }
    const double dmax = s_.dmax();
    for (const SinkholeSample& p : out_.samples) {  // a resumed run knows these already
      if (std::isnan(open_at_) && p.surface_centre < 2 * dmax) open_at_ = p.t;
      if (std::isnan(tc_) && p.surface_settlement >= s_.threshold) tc_ = p.t;
    }
    sim_.run_until([this](const World& ww) { return done(ww); }, s_.max_drain_time - (sim_.world().time - ds_.t0),
                   every);
    sim_.clear_observers();
    out_.stages = detect_stages(out_.samples, s_);
    out_.critical_time = out_.stages.stage3;
    out_.particle_steps = sim_.phase_times().particle_steps;
    out_.stepping_seconds = sim_.phase_times().stepping;
    out_.final_state = sim_.world();
    return std::move(out_);
  }

 private:
  // the front layer and the surface grains above the gate, by id, from the positions at the gate
  // opening (x_origin)
  void mark_grains(const Particles& P) {
    const double half_gate = 0.5 * s_.gate_width, dmax = s_.dmax();
    front_by_id_.assign(sim_.world().next_id, 0), surface_by_id_.assign(sim_.world().next_id, 0);
    for (std::size_t i = 0; i < P.size(); ++i) {
      const Vec3& x = P.x_origin[i];
      if (!s_.periodic_y && x.y - P.radius[i] < s_.front_gap * s_.dmin()) front_by_id_[P.id[i]] = 1;
      if (std::fabs(x.x) <= half_gate && x.z + P.radius[i] > ds_.surface_height - dmax) surface_by_id_[P.id[i]] = 1;
    }
    if (s_.periodic_y) front_by_id_.assign(front_by_id_.size(), 1);  // no face: the whole thickness is seen
  }

  // The stop: s.after_open after the gate's centre is open to the floor, or stop_after_tc x T_c.
  bool done(const World& ww) {
    if (out_.samples.empty()) return false;
    const double t = ww.time - ds_.t0;
    if (std::isnan(open_at_) && out_.samples.back().surface_centre < 2 * s_.dmax()) open_at_ = t;
    if (std::isnan(tc_) && out_.samples.back().surface_settlement >= s_.threshold) tc_ = out_.samples.back().t;
    if (s_.stop_after_tc > 0 && !std::isnan(tc_) && t >= s_.stop_after_tc * tc_) return true;
    return !std::isnan(open_at_) && t >= open_at_ + s_.after_open;
  }

  void keep_network(const World& ww, const std::vector<ContactRecord>& contacts) {
    const double tt = ww.time - ds_.t0;
    if (tt < ds_.next_network - 1e-12) return;
    ds_.next_network += s_.network_interval;
    NetworkFrame nf;
    nf.t = tt;
    slot_.assign(ww.next_id, -1);
    for (std::size_t i = 0; i < ww.particles.size(); ++i) slot_[ww.particles.id[i]] = static_cast<int>(i);
    for (const ContactRecord& c : contacts) {
      if (c.id_j < 0) continue;
      const Vec3& a = ww.particles.x[slot_[c.id_i]];
      const Vec3& b = ww.particles.x[slot_[c.id_j]];
      nf.x1.push_back(static_cast<float>(a.x)), nf.z1.push_back(static_cast<float>(a.z));
      nf.x2.push_back(static_cast<float>(b.x)), nf.z2.push_back(static_cast<float>(b.z));
      nf.force.push_back(static_cast<float>(c.normal_force));
    }
    out_.networks.push_back(std::move(nf));
  }

  // the settlement of the surface grains above the gate, and the top of the grains over its centre
  void surface_of(const Particles& Q, SinkholeSample& p) {
    const double half_gate = 0.5 * s_.gate_width;
    inc_front_.assign(Q.size(), 0), inc_all_.assign(Q.size(), 1);
    double sw = 0, centre_top = 0;
    int ns = 0;
    for (std::size_t i = 0; i < Q.size(); ++i) {
      inc_front_[i] = front_by_id_[Q.id[i]];
      if (surface_by_id_[Q.id[i]]) sw += Q.x[i].z - Q.x_origin[i].z, ++ns;
      if (std::fabs(Q.x[i].x) < 0.5 * half_gate && Q.x[i].z > -Q.radius[i])
        centre_top = std::max(centre_top, Q.x[i].z + Q.radius[i]);
    }
    p.surface_settlement = ns > 0 ? -sw / ns : (out_.samples.empty() ? 0.0 : out_.samples.back().surface_settlement);
    p.surface_centre = centre_top;
  }

  // The strong shares above the gate and at its shoulders (SinkholeSample), by contact point.
  void zone_shares(const std::vector<ContactRecord>& contacts, double domain_mean, SinkholeSample& p) const {
    const double B = s_.gate_width, H = s_.soil_height;
    measure::ZoneShare gate, shoulders;
    for (const ContactRecord& c : contacts) {
      if (c.id_j < 0 || c.point.z < 0 || c.point.z > H) continue;
      const double ax = std::fabs(c.point.x);
      if (ax < B)
        gate.add(c.normal_force, domain_mean);
      else if (ax < 3 * B)
        shoulders.add(c.normal_force, domain_mean);
    }
    p.strong_gate_zone = gate.fraction(), p.strong_shoulders = shoulders.fraction();
  }

  void observe(const World& ww) {
    SinkholeSample p;
    p.t = ww.time - ds_.t0;
    p.particles = ww.particles.size();
    p.lost = ww.removed.size() - ds_.lost0;
    for (std::size_t k = ds_.lost0; k < ww.removed.size(); ++k) p.lost_mass += ww.removed[k].mass;
    const Particles& Q = ww.particles;
    surface_of(Q, p);
    GridFrame f;
    f.t = p.t;
    f.front = measure::make_displacement_grid(x0_, z0_, s_.spacing, s_.spacing, nx_, nz_);
    f.whole = f.front;
    f.front.source = "DEM front layer (gap to the front face < " + std::to_string(s_.front_gap) + " d_min)";
    f.whole.source = "DEM whole thickness";
    measure::gather_particle_displacements(f.front, Q.x_origin, Q.x, inc_front_, s_.subset);
    measure::gather_particle_displacements(f.whole, Q.x_origin, Q.x, inc_all_, s_.subset);
    const double half_gate = 0.5 * s_.gate_width;
    p.z_displaced = displaced_height(f.whole, half_gate, s_.threshold);
    p.z_front = displaced_height(f.front, half_gate, s_.threshold);
    const std::vector<ContactRecord> contacts = collect_contacts(ww);
    keep_network(ww, contacts);
    std::vector<double> forces;
    for (const ContactRecord& c : contacts)
      if (c.id_j >= 0) forces.push_back(c.normal_force);
    const measure::ContactStats cs = measure::contact_stats(forces, Q.size());
    p.strong_fraction = cs.strong_fraction, p.coordination = cs.coordination, p.mean_force = cs.mean_force;
    zone_shares(contacts, cs.mean_force, p);
    p.contacts = cs.contacts;
    p.kinetic_energy = sim_.kinetic_energy();
    out_.samples.push_back(p);
    out_.frames.push_back(std::move(f));
    if (opt_.on_sample) opt_.on_sample(p);
    if (opt_.on_observe) opt_.on_observe(ww, out_.samples.back());
    if (opt_.on_checkpoint && opt_.checkpoint_due && opt_.checkpoint_due()) opt_.on_checkpoint(ww, out_, ds_);
  }

  const SinkholeSpec& s_;
  const DrainOptions& opt_;
  Simulation& sim_;
  const WallId floor_;
  SinkholeResult out_;
  DrainState ds_;
  std::vector<char> front_by_id_, surface_by_id_, inc_front_, inc_all_;
  std::vector<int> slot_;
  int nx_ = 0, nz_ = 0;
  double x0_ = 0, z0_ = 0;
  double open_at_ = NAN, tc_ = NAN;
};

}  // namespace

SinkholeResult run_drainage(const SinkholeSpec& s, World packing, const DrainOptions& opt, const DrainResume* resume) {
  validate_spec(s);
  Simulation sim(resume ? resume->world : std::move(packing));
  Settings st = sim.world().settings;
  st.threads = s.threads;
  sim.set_settings(st);
  set_friction(sim, s, s.friction, s.rolling_friction);
  Drainage d(s, opt, sim, resume);
  return d.run(resume != nullptr);
}

namespace {
constexpr double SinkholeSpec::*kDrainFriction[6] = {&SinkholeSpec::friction,      &SinkholeSpec::rolling_friction,
                                                     &SinkholeSpec::face_friction, &SinkholeSpec::face_rolling_friction,
                                                     &SinkholeSpec::box_friction,  &SinkholeSpec::box_rolling_friction};
}  // namespace

SinkholeExperiment::SinkholeExperiment(SinkholeSpec spec) : spec_(std::move(spec)) { fix_packing_inputs(); }

void SinkholeExperiment::fix_packing_inputs() {
  for (int k = 0; k < 6; ++k) packing_friction_[k] = spec_.*kDrainFriction[k];
}

void SinkholeExperiment::set_option(const std::string& name, const std::string& value) {
  if (name == "periodic_y") {
    if (value != "true" && value != "false") throw InputError("sinkhole: periodic_y must be true or false");
    spec_.periodic_y = value == "true";
  } else if (name == "compaction") {
    if (value != "none" && value != "plate" && value != "tap")
      throw InputError("sinkhole: compaction must be \"none\", \"plate\" or \"tap\"");
    spec_.compaction = value;
  } else {
    Experiment::set_option(name, value);
  }
}

std::vector<std::string> SinkholeExperiment::measurement_names() const {
  return {"void_ratio",    "critical_time_s", "stage2_time_s",    "stage3_time_s",
          "stage4_time_s", "lost_mass_kg",    "initial_particles"};
}

void SinkholeExperiment::request_frames(const FrameRequest& r) {
  if (r.times.size() != r.grids.size())
    throw InputError("sinkhole: " + std::to_string(r.times.size()) + " frame times for " +
                     std::to_string(r.grids.size()) + " grids");
  for (double t : r.times)
    if (!(t >= 0)) throw InputError("sinkhole: frame times (s after the gate opened) must be >= 0");
  frames_ = r;
}

SinkholeSpec SinkholeExperiment::packing_spec() const {
  SinkholeSpec p = spec_;
  for (int k = 0; k < 6; ++k) p.*kDrainFriction[k] = packing_friction_[k];
  return p;
}

void SinkholeExperiment::set_packing(std::shared_ptr<const World> packing, const std::string& label) {
  given_packing_ = std::move(packing), given_label_ = label;
}

std::string SinkholeExperiment::packing_key() const {
  if (given_packing_) return "test = sinkhole_trapdoor\ngiven_packing = " + given_label_ + "\n";
  return experiments::packing_key(packing_spec()) + "reequilibrated = by each candidate, under its own friction\n";
}

World SinkholeExperiment::prepare(const StageProgress& progress) const {
  if (given_packing_) return *given_packing_;
  return prepare_packing(packing_spec(), nullptr, 0.0, progress, /*reequilibrate=*/false);
}

measure::Measurements SinkholeExperiment::run(World packing, const StageProgress& progress) const {
  SinkholeSpec s = spec_;
  measure::Measurements m;
  packing = reequilibrate(s, std::move(packing), progress);  // the candidate's friction acts from here on
  m.scalars["void_ratio"] = measure_packing(s, packing).core.void_ratio;
  double t_max = 0;
  for (double t : frames_.times) t_max = std::max(t_max, t);
  if (!frames_.times.empty()) {  // a fit to fields drains until its last frame, no longer
    s.max_drain_time = t_max + 1.5 * s.observe_interval;
    s.stop_after_tc = 0.0;
  }
  const double window = frames_.window > 0 ? frames_.window : s.subset;
  m.frames.resize(frames_.times.size());
  std::vector<char> done(frames_.times.size(), 0);
  DrainOptions d;
  d.progress = progress;
  d.on_observe = [&](const World& w, const SinkholeSample& p) {
    for (std::size_t k = 0; k < frames_.times.size(); ++k) {
      if (done[k] || p.t < frames_.times[k] - 0.5 * s.observe_interval) continue;
      m.frames[k].t = p.t;
      m.frames[k].grid = frames_.grids[k];
      measure::gather_particle_displacements(m.frames[k].grid, w.particles.x_origin, w.particles.x, {}, window);
      done[k] = 1;
    }
  };
  SinkholeResult r = run_drainage(s, std::move(packing), d);
  for (std::size_t k = 0; k < done.size(); ++k)
    if (!done[k])
      m.invalid = "the drainage ended before the frame at t = " + std::to_string(frames_.times[k]) + " s was gathered";
  m.scalars["critical_time_s"] = r.critical_time;
  m.scalars["stage2_time_s"] = r.stages.stage2;
  m.scalars["stage3_time_s"] = r.stages.stage3;
  m.scalars["stage4_time_s"] = r.stages.stage4;
  m.scalars["lost_mass_kg"] = r.samples.empty() ? 0.0 : r.samples.back().lost_mass;
  m.scalars["initial_particles"] = static_cast<double>(r.initial_particles);
  m.particle_steps = r.particle_steps;
  m.stepping_seconds = r.stepping_seconds;
  m.final_state = r.final_state;
  m.detail = std::move(r);
  return m;
}

}  // namespace demcal::experiments
