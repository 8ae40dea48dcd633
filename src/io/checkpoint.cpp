// SPDX-License-Identifier: GPL-3.0-or-later
#include "version.hpp"
#include "io/checkpoint.hpp"

#include <cmath>
#include <cstdio>
#include <type_traits>
#include <filesystem>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "io/hdf5_file.hpp"

namespace demcal::io {

namespace {

constexpr const char* kFormat = "demcal-checkpoint";
constexpr std::int64_t kFormatVersion = 3;  // 2: per-pair touching flags; 3: the contact model, and
                                            // the interactions as named nm x nm datasets

// The fields of an Interaction, each stored as its own dataset /materials/interactions/<name>
// (nm x nm, row a, column b), so that a reader (or h5dump) sees which number is which.
struct InteractionField {
  const char* name;
  double (*get)(const Interaction&);
  void (*set)(Interaction&, double);
};
const InteractionField kInteractionFields[] = {
    {"restitution", [](const Interaction& i) { return i.restitution; },
     [](Interaction& i, double v) { i.restitution = v; }},
    {"friction", [](const Interaction& i) { return i.friction; }, [](Interaction& i, double v) { i.friction = v; }},
    {"rolling_friction", [](const Interaction& i) { return i.rolling_friction; },
     [](Interaction& i, double v) { i.rolling_friction = v; }},
    {"tangential_damping", [](const Interaction& i) { return i.tangential_damping ? 1.0 : 0.0; },
     [](Interaction& i, double v) { i.tangential_damping = v != 0.0; }},
    {"normal_stiffness", [](const Interaction& i) { return i.normal_stiffness; },
     [](Interaction& i, double v) { i.normal_stiffness = v; }},
    {"tangential_stiffness", [](const Interaction& i) { return i.tangential_stiffness; },
     [](Interaction& i, double v) { i.tangential_stiffness = v; }},
};

std::vector<Vec3> springs(const std::vector<ContactHistory>& h) {
  std::vector<Vec3> v(h.size());
  for (std::size_t k = 0; k < h.size(); ++k) v[k] = h[k].spring;
  return v;
}
std::vector<Vec3> rolls(const std::vector<ContactHistory>& h) {
  std::vector<Vec3> v(h.size());
  for (std::size_t k = 0; k < h.size(); ++k) v[k] = h[k].rolling_torque;
  return v;
}
std::vector<ContactHistory> join(const std::vector<Vec3>& s, const std::vector<Vec3>& r) {
  std::vector<ContactHistory> h(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) h[k] = {s[k], r[k]};
  return h;
}

// Wall definition as a flat record of doubles (order fixed by this function pair).
std::vector<double> wall_record(const Wall& w) {
  return {static_cast<double>(w.kind),
          static_cast<double>(w.material),
          w.point.x,
          w.point.y,
          w.point.z,
          w.normal.x,
          w.normal.y,
          w.normal.z,
          w.axis_u.x,
          w.axis_u.y,
          w.axis_u.z,
          w.half_u,
          w.half_v,
          w.has_hole ? 1.0 : 0.0,
          w.hole_center_u,
          w.hole_center_v,
          w.hole_half_u,
          w.hole_half_v,
          w.hole_open_time,
          w.radius,
          w.length,
          w.motion.velocity.x,
          w.motion.velocity.y,
          w.motion.velocity.z,
          w.motion.start,
          w.motion.stop,
          w.remove_time};
}
Wall wall_from(const std::vector<double>& r, const std::string& name) {
  Wall w;
  w.name = name;
  std::size_t k = 0;
  w.kind = static_cast<WallKind>(static_cast<int>(r[k++]));
  w.material = static_cast<int>(r[k++]);
  w.point = {r[k], r[k + 1], r[k + 2]};
  k += 3;
  w.normal = {r[k], r[k + 1], r[k + 2]};
  k += 3;
  w.axis_u = {r[k], r[k + 1], r[k + 2]};
  k += 3;
  w.half_u = r[k++];
  w.half_v = r[k++];
  w.has_hole = r[k++] != 0.0;
  w.hole_center_u = r[k++];
  w.hole_center_v = r[k++];
  w.hole_half_u = r[k++];
  w.hole_half_v = r[k++];
  w.hole_open_time = r[k++];
  w.radius = r[k++];
  w.length = r[k++];
  w.motion.velocity = {r[k], r[k + 1], r[k + 2]};
  k += 3;
  w.motion.start = r[k++];
  w.motion.stop = r[k++];
  w.remove_time = r[k++];
  return w;
}

}  // namespace

namespace {

// The scalars of the state, its random generator, the config it came from and the caller's markers.
void write_header(H5File& f, const World& w, const CheckpointMeta& meta) {
  f.set_attr("/", "format", std::string(kFormat));
  f.set_attr("/", "format_version", kFormatVersion);
  f.set_attr("/", "code_version", std::string(DEMCAL_VERSION));
  f.set_attr("/", "time", w.time);
  f.set_attr("/", "step", static_cast<std::int64_t>(w.step));
  f.set_attr("/", "dt", w.dt);
  f.set_attr("/", "skin", w.skin);
  f.set_attr("/", "next_id", static_cast<std::int64_t>(w.next_id));
  f.set_attr("/", "rebuilds", static_cast<std::int64_t>(w.rebuilds));
  f.set_attr("/", "forces_valid", static_cast<std::int64_t>(w.forces_valid));
  std::ostringstream rng;
  rng << w.rng;
  f.write_bytes("/rng", rng.str());
  f.write_bytes("/config", meta.config_text);
  f.create_group("/extra");
  for (const auto& [k, v] : meta.extra) f.set_attr("/extra", k, v);
}

// Settings, domain, materials and their interactions.
void write_settings_and_materials(H5File& f, const World& w) {
  // Settings and domain.
  const Settings& s = w.settings;
  f.write("/settings",
          std::vector<double>{s.dt, s.rayleigh_fraction, s.max_rayleigh_fraction, s.gravity.x, s.gravity.y, s.gravity.z,
                              s.skin, double(s.sort_every), s.max_overlap_fraction, double(s.threads)});
  const BoxShaking& sh = w.shaking;
  f.write("/shaking",
          std::vector<double>{sh.amplitude.x, sh.amplitude.y, sh.amplitude.z, sh.frequency, sh.start, sh.end});
  f.write("/domain", std::vector<double>{w.domain.lo.x, w.domain.lo.y, w.domain.lo.z, w.domain.hi.x, w.domain.hi.y,
                                         w.domain.hi.z, double(w.domain.periodic[0]), double(w.domain.periodic[1]),
                                         double(w.domain.periodic[2])});
  // Materials and interactions.
  const int nm = w.material_count();
  std::vector<double> mats;
  std::string names;
  for (const auto& m : w.materials) {
    mats.insert(mats.end(), {m.youngs_modulus, m.poisson_ratio, m.density});
    names += m.name + '\n';
  }
  f.write("/materials/properties", mats);
  f.write_bytes("/materials/names", names);
  f.set_attr("/", "contact_model", w.contact_model);
  std::vector<int> given;
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b) given.push_back(w.interaction_given[a][b]);
  f.write("/materials/interactions/given", given);
  for (const auto& field : kInteractionFields) {
    std::vector<double> v;
    for (int a = 0; a < nm; ++a)
      for (int b = 0; b < nm; ++b) v.push_back(field.get(w.interactions[a][b]));
    f.write(std::string("/materials/interactions/") + field.name, v);
  }
}

// Particles, the neighbour list and the contact histories.
void write_particles_and_pairs(H5File& f, const World& w) {
  // Particles.
  w.particles.for_each_named([&](const char* name, const auto& a) { f.write(std::string("/particles/") + name, a); });
  f.write("/particles/x_ref", w.x_ref);

  // Neighbour list and contact histories.
  f.write("/pairs/offset", w.pairs.offset);
  f.write("/pairs/partner", w.pairs.partner);
  f.write("/pairs/spring", springs(w.pairs.history));
  f.write("/pairs/rolling_torque", rolls(w.pairs.history));
  f.write("/pairs/shift", w.pairs.shift);
  f.write("/pairs/touching", std::vector<int>(w.pairs.touching.begin(), w.pairs.touching.end()));
}

// Walls (with their contact histories), sinks and the removed spheres.
void write_walls_and_sinks(H5File& f, const World& w) {
  // Walls.
  std::string wall_names;
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const std::string g = "/walls/" + std::to_string(k);
    wall_names += w.walls[k].name + '\n';
    f.write(g + "/definition", wall_record(w.walls[k]));
    f.write(g + "/spring", springs(w.wall_history[k]));
    f.write(g + "/rolling_torque", rolls(w.wall_history[k]));
    f.write(g + "/candidates", w.wall_candidates[k]);
    f.write(g + "/touching", std::vector<int>(w.wall_touching[k].begin(), w.wall_touching[k].end()));
    f.write(g + "/offset_ref", std::vector<Vec3>{w.wall_offset_ref[k]});
  }
  f.write_bytes("/walls/names", wall_names);

  // Sinks and removals.
  std::vector<double> sinks;
  std::string sink_names;
  for (const auto& s2 : w.sinks) {
    sinks.insert(sinks.end(), {s2.lo.x, s2.lo.y, s2.lo.z, s2.hi.x, s2.hi.y, s2.hi.z});
    sink_names += s2.name + '\n';
  }
  f.write("/sinks/boxes", sinks);
  f.write_bytes("/sinks/names", sink_names);
  std::vector<double> rt, rm;
  std::vector<std::int64_t> rid;
  std::vector<int> rs;
  for (const auto& r : w.removed) {
    rt.push_back(r.time);
    rm.push_back(r.mass);
    rid.push_back(r.id);
    rs.push_back(r.sink);
  }
  f.write("/removed/time", rt);
  f.write("/removed/mass", rm);
  f.write("/removed/id", rid);
  f.write("/removed/sink", rs);
}

}  // namespace

void write_checkpoint(const std::string& path, const World& w, const CheckpointMeta& meta) {
  // Mode::Replace writes under a temporary name of this process and thread: evaluations running
  // side by side (threads or MPI ranks) may write the same packing at once; each renames its
  // complete file into place, and a failed write leaves the last good file.
  H5File f(path, H5File::Mode::Replace);
  write_header(f, w, meta);
  write_settings_and_materials(f, w);
  write_particles_and_pairs(f, w);
  write_walls_and_sinks(f, w);
  f.commit();
}

namespace {

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Every length, index and value a later step relies on, checked before anything is built from
// them: a damaged or hand-made file is refused by name, never a crash or a silent wrong state.
struct Checker {
  const std::string& path;
  [[noreturn]] void bad(const std::string& what) const {
    throw InputError("checkpoint '" + path + "' is damaged or not demcal's: " + what);
  }
  void length(const std::string& name, std::size_t got, std::size_t want) const {
    if (got != want) bad(name + " holds " + std::to_string(got) + " values, expected " + std::to_string(want));
  }
  void finite(const std::string& name, double v) const {
    if (!std::isfinite(v)) bad(name + " is not finite");
  }
  void finite(const std::string& name, const std::vector<Vec3>& v) const {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i].x) || !std::isfinite(v[i].y) || !std::isfinite(v[i].z))
        bad(name + "[" + std::to_string(i) + "] is not finite");
  }
  template <class T>
  void indices(const std::string& name, const std::vector<T>& v, long long lo, long long hi) const {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] < lo || v[i] >= hi)
        bad(name + "[" + std::to_string(i) + "] = " + std::to_string(v[i]) + " outside [" + std::to_string(lo) + ", " +
            std::to_string(hi) + ")");
  }
};

void check_particles_and_pairs(const World& w, const Checker& c) {
  const auto& P = w.particles;
  const std::size_t n = P.id.size();
  P.for_each_named([&](const char* name, const auto& a) { c.length(std::string("/particles/") + name, a.size(), n); });
  // x_ref empty: no neighbour list since the last insertion (the next step builds one); the pair
  // arrays are then the list of the particles before it, which the rebuild carries over.
  const bool listed = !w.x_ref.empty();
  if (listed) c.length("/particles/x_ref", w.x_ref.size(), n);
  c.indices("/particles/material", P.material, 0, w.material_count());
  for (std::size_t i = 0; i < n; ++i) {
    if (!(P.radius[i] > 0) || !std::isfinite(P.radius[i]))
      c.bad("/particles/radius[" + std::to_string(i) + "] is not > 0");
    if (!(P.mass[i] > 0) || !std::isfinite(P.mass[i])) c.bad("/particles/mass[" + std::to_string(i) + "] is not > 0");
    if (P.id[i] < 0 || P.id[i] >= w.next_id) c.bad("/particles/id[" + std::to_string(i) + "] is not below next_id");
  }
  for (const char* name : {"x", "v", "omega", "force", "torque", "x_origin"}) {
    const std::vector<Vec3>* a = nullptr;
    P.for_each_named([&](const char* nm, const auto& arr) {
      if constexpr (std::is_same_v<std::decay_t<decltype(arr)>, std::vector<Vec3>>)
        if (std::string(nm) == name) a = &arr;
    });
    if (a) c.finite(std::string("/particles/") + name, *a);
  }
  c.finite("/particles/x_ref", w.x_ref);
  const auto& L = w.pairs;
  const std::size_t rows = listed || L.offset.empty() ? n : L.offset.size() - 1;
  if (rows > n) c.bad("/pairs/offset has " + std::to_string(rows) + " rows for " + std::to_string(n) + " particles");
  if (!listed && L.offset.empty()) {
    c.length("/pairs/partner", L.partner.size(), 0);
    c.length("/pairs/spring", L.history.size(), 0);
    c.length("/pairs/touching", L.touching.size(), 0);
    return;
  }
  c.length("/pairs/offset", L.offset.size(), rows + 1);
  if (L.offset.front() != 0) c.bad("/pairs/offset does not start at 0");
  for (std::size_t i = 0; i < rows; ++i)
    if (L.offset[i + 1] < L.offset[i]) c.bad("/pairs/offset decreases at " + std::to_string(i));
  c.length("/pairs/partner", L.partner.size(), static_cast<std::size_t>(L.offset.back()));
  c.indices("/pairs/partner", L.partner, 0, static_cast<long long>(n));
  c.length("/pairs/spring", L.history.size(), L.partner.size());
  c.length("/pairs/touching", L.touching.size(), L.partner.size());
  if (!L.shift.empty()) c.length("/pairs/shift", L.shift.size(), L.partner.size());
}

void check_world(const World& w, const std::string& path) {
  const Checker c{path};
  for (auto [name, v] : {std::pair{"time", w.time}, {"dt", w.dt}, {"skin", w.skin}})
    c.finite(std::string("/") + name, v);
  if (w.dt < 0 || w.skin < 0 || w.next_id < 0 || w.step < 0) c.bad("a negative time step, skin, step or next_id");
  for (int a = 0; a < 3; ++a)
    if (!(w.domain.hi[a] > w.domain.lo[a]) || !std::isfinite(w.domain.hi[a] - w.domain.lo[a]))
      c.bad("/domain is empty or not finite");
  c.finite("/settings gravity", norm2(w.settings.gravity));
  c.finite("/shaking", norm2(w.shaking.amplitude) + w.shaking.frequency + w.shaking.start + w.shaking.end);
  check_particles_and_pairs(w, c);
  const std::size_t n = w.particles.size();
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const std::string g = "/walls/" + std::to_string(k);
    const Wall& wall = w.walls[k];
    if (wall.material < 0 || wall.material >= w.material_count())
      c.bad(g + " names material " + std::to_string(wall.material));
    c.finite(g + "/definition", {wall.point, wall.normal, wall.axis_u, wall.motion.velocity});
    c.length(g + "/spring", w.wall_history[k].size(), n);
    c.length(g + "/touching", w.wall_touching[k].size(), n);
    c.indices(g + "/candidates", w.wall_candidates[k], 0, static_cast<long long>(n));
    c.finite(g + "/offset_ref", std::vector<Vec3>{w.wall_offset_ref[k]});
  }
}

}  // namespace

namespace {

// The file's format and version, checked, and the state's scalars.
void read_header(const H5File& f, const std::string& path, World& w, CheckpointMeta* meta) {
  if (!f.exists("/particles") || f.attr_string("/", "format") != kFormat)
    throw InputError("file '" + path + "' is not a demcal checkpoint");
  if (f.attr_int64("/", "format_version") != kFormatVersion)
    throw InputError("checkpoint '" + path + "' has format version " +
                     std::to_string(f.attr_int64("/", "format_version")) + ", this demcal reads version " +
                     std::to_string(kFormatVersion));
  w.time = f.attr_double("/", "time");
  w.step = f.attr_int64("/", "step");
  w.dt = f.attr_double("/", "dt");
  w.skin = f.attr_double("/", "skin");
  w.next_id = f.attr_int64("/", "next_id");
  w.rebuilds = f.attr_int64("/", "rebuilds");
  w.forces_valid = f.attr_int64("/", "forces_valid") != 0;
  {
    std::istringstream rng(f.read_bytes("/rng"));
    rng >> w.rng;
  }
  if (meta) meta->config_text = f.read_bytes("/config");
}

void read_settings_and_materials(const H5File& f, const Checker& c, World& w) {
  const auto s = f.read_doubles("/settings");
  c.length("/settings", s.size(), 10);
  w.settings = {s[0], s[1], s[2], {s[3], s[4], s[5]}, s[6], int(s[7]), s[8], int(s[9])};
  if (f.exists("/shaking")) {  // absent in checkpoints written before box shaking existed: none
    const auto sh = f.read_doubles("/shaking");
    c.length("/shaking", sh.size(), 6);
    w.shaking = {{sh[0], sh[1], sh[2]}, sh[3], sh[4], sh[5]};
  }
  const auto d = f.read_doubles("/domain");
  c.length("/domain", d.size(), 9);
  w.domain.lo = {d[0], d[1], d[2]};
  w.domain.hi = {d[3], d[4], d[5]};
  w.domain.periodic = {d[6] != 0, d[7] != 0, d[8] != 0};

  const auto mats = f.read_doubles("/materials/properties");
  const auto names = lines(f.read_bytes("/materials/names"));
  c.length("/materials/properties", mats.size(), 3 * names.size());
  for (std::size_t k = 0; k < names.size(); ++k)
    w.materials.push_back({names[k], mats[3 * k], mats[3 * k + 1], mats[3 * k + 2]});
  const int nm = w.material_count();
  w.contact_model = f.attr_string("/", "contact_model");
  try {
    find_contact_model(w.contact_model);
  } catch (const InputError& e) {
    c.bad(e.what());
  }
  const std::size_t pairs = static_cast<std::size_t>(nm) * nm;
  const auto given = f.read_ints("/materials/interactions/given");
  c.length("/materials/interactions/given", given.size(), pairs);
  w.interactions.assign(nm, std::vector<Interaction>(nm));
  w.interaction_given.assign(nm, std::vector<bool>(nm, false));
  w.pair_law.assign(nm * nm, PairLaw{});
  for (const auto& field : kInteractionFields) {
    const std::string name = std::string("/materials/interactions/") + field.name;
    const auto v = f.read_doubles(name);
    c.length(name, v.size(), pairs);
    for (std::size_t k = 0; k < pairs; ++k) c.finite(name, v[k]), field.set(w.interactions[k / nm][k % nm], v[k]);
  }
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b) {
      w.interaction_given[a][b] = given[static_cast<std::size_t>(a) * nm + b] != 0;
      if (w.interaction_given[a][b])
        w.pair_law[a * nm + b] = make_pair_law(w.materials[a], w.materials[b], w.interactions[a][b]);
    }
}

void read_particles_and_pairs(const H5File& f, const Checker& c, World& w) {
  w.particles.for_each_named([&](const char* name, auto& a) { f.read(std::string("/particles/") + name, a); });
  w.x_ref = f.read_vec3s("/particles/x_ref");

  w.pairs.offset = f.read_ints("/pairs/offset");
  w.pairs.partner = f.read_ints("/pairs/partner");
  {
    const auto spring = f.read_vec3s("/pairs/spring"), roll = f.read_vec3s("/pairs/rolling_torque");
    c.length("/pairs/rolling_torque", roll.size(), spring.size());
    w.pairs.history = join(spring, roll);
  }
  w.pairs.shift = f.read_vec3s("/pairs/shift");
  {
    const auto t = f.read_ints("/pairs/touching");
    w.pairs.touching.assign(t.begin(), t.end());
  }
  w.pairs.index_rows();
}

void read_walls_and_sinks(const H5File& f, const Checker& c, World& w) {
  const auto wall_names = lines(f.read_bytes("/walls/names"));
  for (std::size_t k = 0; k < wall_names.size(); ++k) {
    const std::string g = "/walls/" + std::to_string(k);
    const auto def = f.read_doubles(g + "/definition");
    c.length(g + "/definition", def.size(), wall_record(Wall{}).size());
    if (def[0] != 0 && def[0] != 1 && def[0] != 2) c.bad(g + "/definition has no known wall kind");
    w.walls.push_back(wall_from(def, wall_names[k]));
    const auto spring = f.read_vec3s(g + "/spring"), roll = f.read_vec3s(g + "/rolling_torque");
    c.length(g + "/rolling_torque", roll.size(), spring.size());
    w.wall_history.push_back(join(spring, roll));
    w.wall_candidates.push_back(f.read_ints(g + "/candidates"));
    {
      const auto t = f.read_ints(g + "/touching");
      w.wall_touching.emplace_back(t.begin(), t.end());
    }
    const auto off = f.read_vec3s(g + "/offset_ref");
    c.length(g + "/offset_ref", off.size(), 1);
    w.wall_offset_ref.push_back(off[0]);
  }
  const auto sinks = f.read_doubles("/sinks/boxes");
  const auto sink_names = lines(f.read_bytes("/sinks/names"));
  c.length("/sinks/boxes", sinks.size(), 6 * sink_names.size());
  for (std::size_t k = 0; k < sink_names.size(); ++k)
    w.sinks.push_back({sink_names[k],
                       {sinks[6 * k], sinks[6 * k + 1], sinks[6 * k + 2]},
                       {sinks[6 * k + 3], sinks[6 * k + 4], sinks[6 * k + 5]}});
  const auto rt = f.read_doubles("/removed/time");
  const auto rm = f.read_doubles("/removed/mass");
  const auto rid = f.read_int64s("/removed/id");
  const auto rs = f.read_ints("/removed/sink");
  c.length("/removed/mass", rm.size(), rt.size());
  c.length("/removed/id", rid.size(), rt.size());
  c.length("/removed/sink", rs.size(), rt.size());
  for (std::size_t k = 0; k < rt.size(); ++k) w.removed.push_back({rt[k], rid[k], rm[k], rs[k]});
}

}  // namespace

World read_checkpoint(const std::string& path, CheckpointMeta* meta) {
  H5File f(path, H5File::Mode::Read);
  World w;
  read_header(f, path, w, meta);
  const Checker c{path};
  read_settings_and_materials(f, c, w);
  read_particles_and_pairs(f, c, w);
  read_walls_and_sinks(f, c, w);
  if (meta) {
    // Attributes of /extra are the caller's markers; read the ones it asks for via extra keys.
    for (auto& [k, v] : meta->extra) v = f.attr_string("/extra", k);
  }
  check_world(w, path);
  return w;
}

}  // namespace demcal::io
