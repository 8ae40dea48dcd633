#include "version.hpp"
#include "io/checkpoint.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "core/error.hpp"
#include "io/hdf5_file.hpp"

namespace demcal::io {

namespace {

constexpr const char* kFormat = "demcal-checkpoint";
constexpr std::int64_t kFormatVersion = 2;  // 2: per-pair touching flags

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
  return {static_cast<double>(w.kind), static_cast<double>(w.material), w.point.x, w.point.y, w.point.z,
          w.normal.x, w.normal.y, w.normal.z, w.axis_u.x, w.axis_u.y, w.axis_u.z, w.half_u, w.half_v,
          w.has_hole ? 1.0 : 0.0, w.hole_center_u, w.hole_center_v, w.hole_half_u, w.hole_half_v,
          w.hole_open_time, w.radius, w.length, w.motion.velocity.x, w.motion.velocity.y, w.motion.velocity.z,
          w.motion.start, w.motion.stop, w.remove_time};
}
Wall wall_from(const std::vector<double>& r, const std::string& name) {
  Wall w;
  w.name = name;
  std::size_t k = 0;
  w.kind = static_cast<WallKind>(static_cast<int>(r[k++]));
  w.material = static_cast<int>(r[k++]);
  w.point = {r[k], r[k + 1], r[k + 2]}; k += 3;
  w.normal = {r[k], r[k + 1], r[k + 2]}; k += 3;
  w.axis_u = {r[k], r[k + 1], r[k + 2]}; k += 3;
  w.half_u = r[k++]; w.half_v = r[k++];
  w.has_hole = r[k++] != 0.0;
  w.hole_center_u = r[k++]; w.hole_center_v = r[k++]; w.hole_half_u = r[k++]; w.hole_half_v = r[k++];
  w.hole_open_time = r[k++];
  w.radius = r[k++]; w.length = r[k++];
  w.motion.velocity = {r[k], r[k + 1], r[k + 2]}; k += 3;
  w.motion.start = r[k++]; w.motion.stop = r[k++];
  w.remove_time = r[k++];
  return w;
}

}  // namespace

void write_checkpoint(const std::string& path, const World& w, const CheckpointMeta& meta) {
  // A temporary name of this process and thread: evaluations running side by side (threads or MPI
  // ranks) may write the same packing at once; each renames its complete file into place.
  std::ostringstream tmp_name;
  tmp_name << path << ".tmp." << ::getpid() << "." << std::this_thread::get_id();
  const std::string tmp = tmp_name.str();
  {
    H5File f(tmp, H5File::Mode::Create);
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

    // Settings and domain.
    const Settings& s = w.settings;
    f.write("/settings", std::vector<double>{s.dt, s.rayleigh_fraction, s.max_rayleigh_fraction, s.gravity.x,
                                             s.gravity.y, s.gravity.z, s.skin, double(s.sort_every),
                                             s.max_overlap_fraction, double(s.threads)});
    f.write("/domain", std::vector<double>{w.domain.lo.x, w.domain.lo.y, w.domain.lo.z, w.domain.hi.x, w.domain.hi.y,
                                           w.domain.hi.z, double(w.domain.periodic[0]), double(w.domain.periodic[1]),
                                           double(w.domain.periodic[2])});
    // Materials and interactions.
    const int nm = w.material_count();
    std::vector<double> mats, inter;
    std::string names;
    for (const auto& m : w.materials) {
      mats.insert(mats.end(), {m.youngs_modulus, m.poisson_ratio, m.density});
      names += m.name + '\n';
    }
    for (int a = 0; a < nm; ++a)
      for (int b = 0; b < nm; ++b) {
        const Interaction& in = w.interactions[a][b];
        inter.insert(inter.end(), {w.interaction_given[a][b] ? 1.0 : 0.0, in.restitution, in.friction,
                                   in.rolling_friction, in.tangential_damping ? 1.0 : 0.0});
      }
    f.write("/materials/properties", mats);
    f.write_bytes("/materials/names", names);
    f.write("/materials/interactions", inter);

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
    for (const auto& r : w.removed) { rt.push_back(r.time); rm.push_back(r.mass); rid.push_back(r.id); rs.push_back(r.sink); }
    f.write("/removed/time", rt);
    f.write("/removed/mass", rm);
    f.write("/removed/id", rid);
    f.write("/removed/sink", rs);
    f.flush();
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError("checkpoint '" + path + "': cannot move the finished file into place: " + ec.message());
}

namespace {

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

World read_checkpoint(const std::string& path, CheckpointMeta* meta) {
  H5File f(path, H5File::Mode::Read);
  if (!f.exists("/particles") || f.attr_string("/", "format") != kFormat)
    throw InputError("file '" + path + "' is not a demcal checkpoint");
  if (f.attr_int64("/", "format_version") != kFormatVersion)
    throw InputError("checkpoint '" + path + "' has format version " + std::to_string(f.attr_int64("/", "format_version")) +
                     ", this demcal reads version " + std::to_string(kFormatVersion));
  World w;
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

  const auto s = f.read_doubles("/settings");
  w.settings = {s[0], s[1], s[2], {s[3], s[4], s[5]}, s[6], int(s[7]), s[8], int(s[9])};
  const auto d = f.read_doubles("/domain");
  w.domain.lo = {d[0], d[1], d[2]};
  w.domain.hi = {d[3], d[4], d[5]};
  w.domain.periodic = {d[6] != 0, d[7] != 0, d[8] != 0};

  const auto mats = f.read_doubles("/materials/properties");
  const auto names = lines(f.read_bytes("/materials/names"));
  for (std::size_t k = 0; k < names.size(); ++k) w.materials.push_back({names[k], mats[3 * k], mats[3 * k + 1], mats[3 * k + 2]});
  const int nm = w.material_count();
  const auto inter = f.read_doubles("/materials/interactions");
  w.interactions.assign(nm, std::vector<Interaction>(nm));
  w.interaction_given.assign(nm, std::vector<bool>(nm, false));
  w.pair_law.assign(nm * nm, PairLaw{});
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b) {
      const double* r = &inter[5 * (a * nm + b)];
      w.interaction_given[a][b] = r[0] != 0;
      w.interactions[a][b] = {r[1], r[2], r[3], r[4] != 0};
      if (w.interaction_given[a][b]) w.pair_law[a * nm + b] = make_pair_law(w.materials[a], w.materials[b], w.interactions[a][b]);
    }

  w.particles.for_each_named([&](const char* name, auto& a) { f.read(std::string("/particles/") + name, a); });
  w.x_ref = f.read_vec3s("/particles/x_ref");

  w.pairs.offset = f.read_ints("/pairs/offset");
  w.pairs.partner = f.read_ints("/pairs/partner");
  w.pairs.history = join(f.read_vec3s("/pairs/spring"), f.read_vec3s("/pairs/rolling_torque"));
  w.pairs.shift = f.read_vec3s("/pairs/shift");
  {
    const auto t = f.read_ints("/pairs/touching");
    w.pairs.touching.assign(t.begin(), t.end());
  }

  const auto wall_names = lines(f.read_bytes("/walls/names"));
  for (std::size_t k = 0; k < wall_names.size(); ++k) {
    const std::string g = "/walls/" + std::to_string(k);
    w.walls.push_back(wall_from(f.read_doubles(g + "/definition"), wall_names[k]));
    w.wall_history.push_back(join(f.read_vec3s(g + "/spring"), f.read_vec3s(g + "/rolling_torque")));
    w.wall_candidates.push_back(f.read_ints(g + "/candidates"));
    {
      const auto t = f.read_ints(g + "/touching");
      w.wall_touching.emplace_back(t.begin(), t.end());
    }
    w.wall_offset_ref.push_back(f.read_vec3s(g + "/offset_ref").at(0));
  }
  const auto sinks = f.read_doubles("/sinks/boxes");
  const auto sink_names = lines(f.read_bytes("/sinks/names"));
  for (std::size_t k = 0; k < sink_names.size(); ++k)
    w.sinks.push_back({sink_names[k], {sinks[6 * k], sinks[6 * k + 1], sinks[6 * k + 2]},
                       {sinks[6 * k + 3], sinks[6 * k + 4], sinks[6 * k + 5]}});
  const auto rt = f.read_doubles("/removed/time");
  const auto rm = f.read_doubles("/removed/mass");
  const auto rid = f.read_int64s("/removed/id");
  const auto rs = f.read_ints("/removed/sink");
  for (std::size_t k = 0; k < rt.size(); ++k) w.removed.push_back({rt[k], rid[k], rm[k], rs[k]});
  if (meta) {
    // Attributes of /extra are the caller's markers; read the ones it asks for via extra keys.
    for (auto& [k, v] : meta->extra) v = f.attr_string("/extra", k);
  }
  return w;
}

}  // namespace demcal::io
