// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/scene_config.hpp"

#include <algorithm>
#include <map>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "io/toml_reader.hpp"

namespace demcal::io {

namespace {

Vec3 unit_or_fail(Reader& r, const std::string& key, Vec3 v) {
  const double n = norm(v);
  if (!(n > 0)) r.fail(key, "must be a non-zero vector");
  return (1.0 / n) * v;
}

InsertSpec parse_insert(Reader& r, const std::string& src) {
  InsertSpec s;
  s.material = r.string("material");
  s.count = r.integer("count", 0, 0, 100'000'000);
  s.solid_volume = r.number("solid_volume", 0.0, 0.0);
  if ((s.count > 0) == (s.solid_volume > 0)) r.fail("count", "give exactly one of count > 0 or solid_volume > 0");
  s.velocity = r.vec3("velocity", Vec3{});
  s.attempts = static_cast<int>(r.integer("attempts", 2000, 1, 1'000'000));
  if (const toml::table* d = r.table("diameter")) {
    Reader dr(*d, r.where() + ".diameter");
    s.sizes.d_min = dr.number("min", {}, 1e-9, 10.0);
    s.sizes.d_max = dr.number("max", {}, 1e-9, 10.0);
    if (s.sizes.d_max < s.sizes.d_min) dr.fail("max", "must be >= min");
    dr.finish();
  } else if (const toml::table* t = r.table("size_table")) {
    Reader tr(*t, r.where() + ".size_table");
    s.sizes.table_diameter = tr.numbers("diameter");
    s.sizes.table_mass_fraction = tr.numbers("mass_fraction");
    tr.finish();
  } else {
    r.fail("diameter",
           "missing: give diameter = {min, max} (uniform by number) or size_table = {diameter = [...], mass_fraction = "
           "[...]}");
  }
  s.sizes.validate(r.where());
  const toml::table* g = r.table("region");
  if (!g)
    r.fail("region", "missing: give region = {shape = \"box\", lo, hi} or {shape = \"cylinder\", center, radius, z}");
  Reader gr(*g, r.where() + ".region");
  const std::string shape = gr.string("shape", "box");
  if (shape == "box") {
    s.region.shape = RegionShape::Box;
    s.region.lo = gr.vec3("lo");
    s.region.hi = gr.vec3("hi");
  } else if (shape == "cylinder") {
    s.region.shape = RegionShape::Cylinder;
    s.region.center = gr.vec3("center");
    s.region.radius = gr.number("radius", {}, 1e-9);
    auto z = gr.numbers("z", 2);
    s.region.lo.z = z[0];
    s.region.hi.z = z[1];
  } else {
    gr.fail("shape", "'" + shape + "' is not a region shape (expected box or cylinder)");
  }
  if (!(s.region.volume() > 0)) gr.fail("hi", "the region has no volume");
  try {  // when the file is read, before the estimate of the work it would take
    check_solid_volume_fits(s);
  } catch (const InputError& e) {
    r.fail("solid_volume", e.what());
  }
  gr.finish();
  (void)src;
  return s;
}

// [[interaction]]: the pair laws, each pair of materials once.
void read_interactions(Reader& top, const toml::table& root, const std::string& source, Simulation& sim) {
  int k = 0;
  std::map<std::pair<std::string, std::string>, int> pairs;  // a second one for a pair replaced the first
  for (const toml::table* t : array_of_tables(top, root, "interaction")) {
    Reader r(*t, source + " [[interaction]] #" + std::to_string(++k));
    auto names = r.strings("materials", 2);
    const auto pair = std::minmax(names[0], names[1]);
    if (const auto [it, fresh] = pairs.emplace(pair, k); !fresh)
      r.fail("materials", "a second [[interaction]] for (" + pair.first + ", " + pair.second + "), after #" +
                              std::to_string(it->second) + ": give each pair of materials once");
    Interaction in;
    in.restitution = r.number("restitution", {}, 0.05 + 1e-12, 1.0);
    in.friction = r.number("friction", {}, 0.0, 100.0);
    in.rolling_friction = r.number("rolling_friction", 0.0, 0.0, 100.0);
    in.tangential_damping = r.boolean("tangential_damping", true);
    in.normal_stiffness = r.number("normal_stiffness", 0.0, 0.0);          // hooke_history, N/m
    in.tangential_stiffness = r.number("tangential_stiffness", 0.0, 0.0);  // hooke_history, N/m
    r.finish();
    try {
      sim.set_interaction(sim.material_index(names[0]), sim.material_index(names[1]), in);
    } catch (const InputError& e) {
      throw InputError(r.where() + ": " + e.what());
    }
  }
}

}  // namespace

namespace {

// [simulation]: the seed, the contact law, the integrator's settings.
void read_simulation(Reader& top, const std::string& source, Scene& scene) {
  Simulation& sim = scene.sim;
  Settings st;
  {
    const toml::table* t = top.table("simulation");
    static const toml::table empty;
    Reader r(t ? *t : empty, source + " [simulation]");
    scene.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<long long>::max()));
    try {
      sim.set_contact_model(r.string("contact_model", default_contact_model().name));
    } catch (const InputError& e) {
      r.fail("contact_model", e.what());
    }
    st.dt = r.number("dt", 0.0, 0.0, 1.0);
    // below 0.01 (20 times the default's steps) a run takes days for no accuracy a granular test
    // can see (docs/inputs.md, "Limits")
    st.rayleigh_fraction = r.number("rayleigh_fraction", 0.2, 0.01, 0.5);
    st.gravity = r.vec3("gravity", Vec3{0, 0, -9.81});
    st.skin = r.number("skin", 0.0, 0.0, 1.0);
    st.threads = static_cast<int>(r.integer("threads", 0, 0, 1024));
    st.max_overlap_fraction = r.number("max_overlap_fraction", 0.1, 1e-4, 1.0);
    st.sort_every = static_cast<int>(r.integer("sort_every", 20, 0, 1'000'000));
    r.finish();
  }
  sim.set_settings(st);
  sim.mutable_world().rng.seed(scene.seed);
}

// [domain]: the box and its periodic axes.
void read_domain(Reader& top, const std::string& source, Simulation& sim) {
  {
    const toml::table* t = top.table("domain");
    if (!t) top.fail("domain", "missing: give [domain] lo = [x, y, z], hi = [x, y, z]");
    Reader r(*t, source + " [domain]");
    Domain d;
    d.lo = r.vec3("lo");
    d.hi = r.vec3("hi");
    if (r.has("periodic")) {
      const std::vector<bool> p = r.booleans("periodic", 3);
      for (int k = 0; k < 3; ++k) d.periodic[k] = p[k];
    }
    r.finish();
    try {
      sim.set_domain(d);
    } catch (const InputError& e) {
      throw InputError(source + " [domain]: " + e.what());
    }
  }
}

// [[material]]: at least one.
void read_materials(Reader& top, const toml::table& root, const std::string& source, Simulation& sim) {
  int k = 0;
  for (const toml::table* t : array_of_tables(top, root, "material")) {
    Reader r(*t, source + " [[material]] #" + std::to_string(++k));
    Material m;
    m.name = r.string("name");
    m.youngs_modulus = r.number("youngs_modulus", {}, 1e3, 1e13);
    m.poisson_ratio = r.number("poisson_ratio", {}, 0.0, 0.5);
    m.density = r.number("density", {}, 1.0, 1e5);
    r.finish();
    sim.add_material(m);
  }
  if (k == 0) top.fail("material", "missing: give at least one [[material]]");
}

// A [[wall]]'s shape by its type: plane, plate (with a hole), cylinder, box (five or six plates).
std::vector<Wall> read_wall_shape(Reader& r, const std::string& name, const std::string& type, int mat) {
  std::vector<Wall> made;
  if (type == "plane") {
    made.push_back(make_plane(name, r.vec3("point"), unit_or_fail(r, "normal", r.vec3("normal")), mat));
  } else if (type == "plate") {
    const Vec3 normal = unit_or_fail(r, "normal", r.vec3("normal")),
               axis_u = unit_or_fail(r, "axis_u", r.vec3("axis_u"));
    if (norm(cross(normal, axis_u)) < 1e-6)
      r.fail("axis_u", "lies along the normal: give a direction in the plate's plane (its first side)");
    Wall w = make_plate(name, r.vec3("center"), normal, axis_u, r.number("half_u", {}, 1e-9),
                        r.number("half_v", {}, 1e-9), mat);
    if (const toml::table* h = r.table("hole")) {
      Reader hr(*h, r.where() + ".hole");
      w.has_hole = true;
      w.hole_center_u = hr.number("center_u", 0.0);
      w.hole_center_v = hr.number("center_v", 0.0);
      w.hole_half_u = hr.number("half_u", {}, 1e-9);
      w.hole_half_v = hr.number("half_v", {}, 1e-9);
      w.hole_open_time = hr.number("open_at", kNever, 0.0);
      if (std::fabs(w.hole_center_u) - w.hole_half_u >= w.half_u ||
          std::fabs(w.hole_center_v) - w.hole_half_v >= w.half_v)
        hr.fail("center_u", "the hole lies outside its plate (half sides " + io::num(w.half_u) + " x " +
                                io::num(w.half_v) + " m about its centre): nothing would ever fall through it");
      hr.finish();
    }
    made.push_back(w);
  } else if (type == "cylinder") {
    made.push_back(make_cylinder(name, r.vec3("base"), unit_or_fail(r, "axis", r.vec3("axis")),
                                 r.number("radius", {}, 1e-9), r.number("length", {}, 1e-9), mat));
  } else if (type == "box") {
    made =
        make_box(name, r.vec3("lo"), r.vec3("hi"), mat, r.boolean("open_top", false), r.boolean("open_bottom", false));
  } else {
    r.fail("type", "'" + type + "' is not a wall type (expected plane, plate, cylinder or box)");
  }
  return made;
}

// Whether a plate's rectangle reaches into the domain box (closed; periodic axes always).
bool plate_meets_domain(const Wall& w, const Domain& d) {
  const Vec3 v = cross(w.normal, w.axis_u);
  Vec3 lo = w.point, hi = w.point;
  for (double su : {-1.0, 1.0})
    for (double sv : {-1.0, 1.0}) {
      const Vec3 c = w.point + su * w.half_u * w.axis_u + sv * w.half_v * v;
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
    }
  for (int a = 0; a < 3; ++a)
    if (!d.periodic[a] && (hi[a] < d.lo[a] || lo[a] > d.hi[a])) return false;
  return true;
}

// Whether two flat walls (planes or plates) lie in one plane and overlap there: a sphere touching
// the overlap would feel both (twice the wall's stiffness, silently). Plates overlap where no axis
// of either separates their rectangles (the separating-axis test in their common plane).
bool flat_walls_coincide(const Wall& a, const Wall& b) {
  const bool flat_a = a.kind == WallKind::Plane || a.kind == WallKind::Plate;
  const bool flat_b = b.kind == WallKind::Plane || b.kind == WallKind::Plate;
  if (!flat_a || !flat_b) return false;
  const double tol = 1e-9;  // m
  if (std::fabs(std::fabs(dot(a.normal, b.normal)) - 1.0) > 1e-9 || std::fabs(dot(b.point - a.point, a.normal)) > tol)
    return false;
  if (a.kind == WallKind::Plane || b.kind == WallKind::Plane) return true;
  const auto corners = [](const Wall& w) {
    const Vec3 v = cross(w.normal, w.axis_u);
    std::vector<Vec3> c;
    for (double su : {-1.0, 1.0})
      for (double sv : {-1.0, 1.0}) c.push_back(w.point + su * w.half_u * w.axis_u + sv * w.half_v * v);
    return c;
  };
  const std::vector<Vec3> ca = corners(a), cb = corners(b);
  for (const Vec3& axis : {a.axis_u, cross(a.normal, a.axis_u), b.axis_u, cross(b.normal, b.axis_u)}) {
    double lo_a = INFINITY, hi_a = -INFINITY, lo_b = INFINITY, hi_b = -INFINITY;
    for (const Vec3& p : ca) lo_a = std::min(lo_a, dot(p, axis)), hi_a = std::max(hi_a, dot(p, axis));
    for (const Vec3& p : cb) lo_b = std::min(lo_b, dot(p, axis)), hi_b = std::max(hi_b, dot(p, axis));
    if (hi_a <= lo_b + tol || hi_b <= lo_a + tol) return false;  // separated, or only touching along an edge
  }
  return true;
}

// [[wall]]: each with a name of its own, a material, its motion and removal.
void read_walls(Reader& top, const toml::table& root, const std::string& source, Simulation& sim) {
  int k = 0;
  std::map<std::string, int> wall_names;
  for (const toml::table* t : array_of_tables(top, root, "wall")) {
    Reader r(*t, source + " [[wall]] #" + std::to_string(++k));
    const std::string name = r.string("name");
    if (const auto [it, fresh] = wall_names.emplace(name, k); !fresh)
      r.fail("name", "'" + name + "' names wall #" + std::to_string(it->second) +
                         " already: stages move, open and remove walls by name, so names must differ");
    const std::string type = r.string("type");
    int mat;
    try {
      mat = sim.material_index(r.string("material")).index;
    } catch (const InputError& e) {
      r.fail("material", e.what());
    }
    const std::vector<Wall> made = read_wall_shape(r, name, type, mat);
    for (const Wall& w : made) {
      if (w.kind == WallKind::Plate && !plate_meets_domain(w, sim.world().domain))
        r.fail("center",
               "the plate lies wholly outside the domain: no sphere can touch it (check its centre, "
               "sides and normal against [domain])");
      for (const Wall& other : sim.world().walls)
        if (flat_walls_coincide(other, w))
          r.fail(type == "box" ? "lo" : (type == "plane" ? "point" : "center"),
                 "'" + w.name + "' lies in the plane of wall '" + other.name +
                     "' and overlaps it: a sphere touching both would feel two walls (twice the stiffness); "
                     "move one, or give one plate with a hole");
    }
    const Vec3 vel = r.vec3("velocity", Vec3{});
    const double start = r.number("move_start", 0.0, 0.0), stop = r.number("move_stop", kNever, 0.0);
    const double remove = r.number("remove_at", kNever, 0.0);
    r.finish();
    for (Wall w : made) {
      w.motion = {vel, start, stop};
      w.remove_time = remove;
      sim.add_wall(w);
    }
  }
}

// [[sink]]: regions that delete the spheres entering them.
void read_sinks(Reader& top, const toml::table& root, const std::string& source, Simulation& sim) {
  int k = 0;
  for (const toml::table* t : array_of_tables(top, root, "sink")) {
    Reader r(*t, source + " [[sink]] #" + std::to_string(++k));
    sim.add_sink({r.string("name"), r.vec3("lo"), r.vec3("hi")});
    r.finish();
  }
}

// One [[stage]]'s action and its keys.
void read_stage_action(Reader& r, const std::string& source, const Simulation& sim, Stage& s) {
  auto wall_exists = [&](Reader& r, const std::string& name) {
    for (const auto& w : sim.world().walls)
      if (w.name == name) return;
    std::string known;
    for (const auto& w : sim.world().walls) known += (known.empty() ? "" : ", ") + w.name;
    r.fail("wall", "no wall named '" + name + "' (walls: " + known + ")");
  };
  const std::string action = r.string("action");
  if (action == "insert") {
    s.action = StageAction::Insert;
    s.insert = parse_insert(r, source);
    try {
      sim.material_index(s.insert.material);
    } catch (const InputError& e) {
      r.fail("material", e.what());
    }
  } else if (action == "settle") {
    s.action = StageAction::Settle;
    s.max_time = r.number("max_time", {}, 0.0);
    s.min_time = r.number("min_time", 0.0, 0.0);
    if (s.min_time > s.max_time)
      r.fail("min_time", io::num(s.min_time) + " s is above max_time = " + io::num(s.max_time) +
                             " s: the stage would end at max_time unsettled, whatever min_time says");
    s.rest_velocity = r.number("rest_velocity", 2e-4, 0.0);
    if (!(s.rest_velocity > 0))
      r.fail("rest_velocity",
             "0 never ends a settle before max_time: give the rms speed (m/s) at which the packing counts as at "
             "rest, e.g. 2e-4, or use action = \"run\" with a duration");
  } else if (action == "run") {
    s.action = StageAction::Run;
    s.duration = r.number("duration", {}, 0.0);
  } else if (action == "open_hole" || action == "remove_wall") {
    s.action = action == "open_hole" ? StageAction::OpenHole : StageAction::RemoveWall;
    s.wall = r.string("wall");
    wall_exists(r, s.wall);
  } else if (action == "move_wall") {
    s.action = StageAction::MoveWall;
    s.wall = r.string("wall");
    wall_exists(r, s.wall);
    s.velocity = r.vec3("velocity");
    s.duration = r.number("duration", kNever, 0.0);
  } else if (action == "delete_above") {
    s.action = StageAction::DeleteAbove;
    s.z = r.number("z");
  } else {
    r.fail("action", "'" + action +
                         "' is not a stage action (expected insert, settle, run, open_hole, remove_wall, move_wall "
                         "or delete_above)");
  }
}

// [[stage]]: at least one, in order.
void read_stages(Reader& top, const toml::table& root, const std::string& source, Scene& scene) {
  const Simulation& sim = scene.sim;
  int k = 0;
  for (const toml::table* t : array_of_tables(top, root, "stage")) {
    Reader r(*t, source + " [[stage]] #" + std::to_string(++k));
    Stage s;
    s.name = r.string("name");
    read_stage_action(r, source, sim, s);
    r.finish();
    scene.stages.push_back(s);
  }
  if (scene.stages.empty()) top.fail("stage", "missing: give at least one [[stage]]");
  if (scene.stages.size() > kMaxStages)
    top.fail("stage", std::to_string(scene.stages.size()) + " stages, more than the " + std::to_string(kMaxStages) +
                          " a scene may hold (each ends with a checkpoint): join stages of the same action");
}

// The simulated time the stages may take at most: runs, settles (to max_time) and timed wall
// moves; infinite where a move has no end. Inserts, deletions and openings take no time.
double stages_time_bound(const std::vector<Stage>& stages) {
  double t = 0;
  for (const Stage& st : stages) {
    if (st.action == StageAction::Run || st.action == StageAction::MoveWall) t += st.duration;
    if (st.action == StageAction::Settle) t += st.max_time;
  }
  return t;
}

// [output]: where and what a run writes; the displacement's reference stage.
void read_output(Reader& top, const std::string& source, Scene& scene) {
  if (const toml::table* t = top.table("output")) {
    Reader r(*t, source + " [output]");
    scene.output.directory = r.string("directory", "out");
    scene.output.snapshot_interval = r.number("snapshot_interval", 0.0, 0.0);
    if (scene.output.snapshot_interval > 0) {
      const double t = stages_time_bound(scene.stages), n = t / scene.output.snapshot_interval;
      if (std::isfinite(t) && n > static_cast<double>(kMaxSnapshots))
        r.fail("snapshot_interval", io::num(scene.output.snapshot_interval) + " s gives up to " + io::num(n) +
                                        " snapshots over the stages' " + io::num(t) + " s, more than the " +
                                        std::to_string(kMaxSnapshots) + " a run may write: give a longer interval");
    }
    scene.output.contacts = r.boolean("contacts", false);
    // 0: at every progress check (200 steps): for tests of kill and resume
    scene.output.checkpoint_interval = r.number("checkpoint_interval", 300.0, 0.0);
    if (r.has("displacement_from")) {
      scene.output.displacement_from = r.string("displacement_from");
      std::string names;
      bool known = false;
      for (const Stage& st : scene.stages) {
        names += (names.empty() ? "'" : ", '") + st.name + "'";
        known = known || st.name == scene.output.displacement_from;
      }
      if (!known)
        r.fail("displacement_from",
               "'" + scene.output.displacement_from + "' is not a stage (the stages: " + names + ")");
    }
    r.finish();
  }
  if (scene.output.displacement_from.empty())  // default: the gate opening, where a scene opens one
    for (const Stage& st : scene.stages)
      if (st.action == StageAction::OpenHole) {
        scene.output.displacement_from = st.name;
        break;
      }
}

// What the stages may cost (WorkEstimate); the time step as Simulation::prepare chooses it.
WorkEstimate estimate_work(const Scene& scene) {
  WorkEstimate w;
  w.simulated_time = stages_time_bound(scene.stages);
  const World& world = scene.sim.world();
  double particles = static_cast<double>(world.particles.size()), tr = INFINITY, r_min = INFINITY;
  for (std::size_t i = 0; i < world.particles.size(); ++i) r_min = std::min(r_min, world.particles.radius[i]);
  for (const Stage& st : scene.stages) {
    if (st.action != StageAction::Insert) continue;
    const double d = st.insert.sizes.smallest();
    if (!(d > 0)) continue;
    particles +=
        st.insert.count > 0 ? static_cast<double>(st.insert.count) : st.insert.solid_volume / (M_PI / 6.0 * d * d * d);
    tr = std::min(tr, rayleigh_time(world.materials[scene.sim.material_index(st.insert.material).index], 0.5 * d));
  }
  if (std::isfinite(r_min))
    for (const Material& m : world.materials) tr = std::min(tr, rayleigh_time(m, r_min));
  w.time_step = world.settings.dt > 0 ? world.settings.dt : world.settings.rayleigh_fraction * tr;
  w.particles = particles;
  w.steps = w.simulated_time / w.time_step;
  w.particle_steps = w.steps * particles;
  if (!std::isfinite(w.particle_steps)) w.steps = w.particle_steps = NAN;
  return w;
}

}  // namespace

void check_work(const Scene& scene, bool large) {
  const WorkEstimate& w = scene.work;
  if (large || !(w.particle_steps > kMaxParticleSteps)) return;
  throw InputError(scene.source + ": the stages may take up to " + io::num(w.simulated_time) + " s simulated, " +
                   io::num(w.steps) + " steps of " + io::num(w.time_step) + " s with up to " + io::num(w.particles) +
                   " spheres: about " + io::num(w.particle_steps) + " particle-steps (about " +
                   io::num(w.particle_steps / 1e7 / 3600) + " h at 10 M particle-steps/s), above the " +
                   io::num(kMaxParticleSteps) +
                   " a run takes unasked (docs/inputs.md, \"Limits\"): shorten the settles' max_time and the "
                   "runs' durations, or pass --large to run it anyway");
}

Scene load_scene_text(const std::string& text, const std::string& source) {
  toml::table root = parse_toml(text, source);
  Scene scene;
  scene.source = source;
  scene.text = text;
  Reader top(root, source);
  read_simulation(top, source, scene);
  read_domain(top, source, scene.sim);
  read_materials(top, root, source, scene.sim);
  read_interactions(top, root, source, scene.sim);
  read_walls(top, root, source, scene.sim);
  read_sinks(top, root, source, scene.sim);
  read_stages(top, root, source, scene);
  read_output(top, source, scene);
  top.finish();
  scene.work = estimate_work(scene);
  return scene;
}

Scene load_scene_file(const std::string& path) { return load_scene_text(read_config_file(path), path); }

}  // namespace demcal::io
