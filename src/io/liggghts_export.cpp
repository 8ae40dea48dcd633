// SPDX-License-Identifier: GPL-3.0-or-later
// See liggghts_export.hpp. Written from the LIGGGHTS 3.8 documentation of read_data (atom_style
// granular), fix mesh/surface, fix move/mesh, fix wall/gran and fix property/global.
#include "io/liggghts_export.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "core/replaced_file.hpp"
#include "version.hpp"

namespace demcal::io {

namespace {

// The LIGGGHTS 3.8 model line of demcal's contact model (hooke_history has no LIGGGHTS twin: its
// `model hooke` takes the stiffness from E* and a characteristic velocity, not a given spring).
std::string liggghts_model(const std::string& contact_model, const std::string& what) {
  if (contact_model == "hertz_mindlin_epsd2") return "model hertz tangential history rolling_friction epsd2";
  if (contact_model == "hertz_mindlin_cdt") return "model hertz tangential history rolling_friction cdt";
  throw InputError(what + ": contact model " + contact_model + " has no LIGGGHTS 3.8 equivalent to export");
}

// Index of the coordinate axis `v` lies along (+-1 within 1e-12), or -1.
int axis_of(const Vec3& v) {
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    if (std::abs(std::abs(v[a]) - 1.0) < 1e-12 && std::abs(v[b]) < 1e-12 && std::abs(v[c]) < 1e-12) return a;
  }
  return -1;
}

std::string fmt(double x) {  // the shortest of %.15g / %.17g that reads back as x
  char b[40];
  std::snprintf(b, sizeof b, "%.15g", x);
  if (std::strtod(b, nullptr) != x) std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

struct Rect {  // an axis-aligned rectangle in the plane normal to axis `n` at height `h`
  int n;
  double h;
  double lo_u, hi_u, lo_v, hi_v;  // along axes u = (n+1)%3, v = (n+2)%3
};

struct Facet {  // a triangle and its unit normal
  Vec3 normal;
  std::array<Vec3, 3> v;
};

// Two triangles per rectangle.
std::vector<Facet> rect_facets(const std::vector<Rect>& rects) {
  std::vector<Facet> out;
  for (const Rect& r : rects) {
    const int u = (r.n + 1) % 3, v = (r.n + 2) % 3;
    auto corner = [&](double cu, double cv) {
      Vec3 p{};
      p[r.n] = r.h, p[u] = cu, p[v] = cv;
      return p;
    };
    const Vec3 c[4] = {corner(r.lo_u, r.lo_v), corner(r.hi_u, r.lo_v), corner(r.hi_u, r.hi_v), corner(r.lo_u, r.hi_v)};
    Vec3 nrm{};
    nrm[r.n] = 1.0;
    out.push_back({nrm, {c[0], c[1], c[2]}});
    out.push_back({nrm, {c[0], c[2], c[3]}});
  }
  return out;
}

// A cylinder's side, its axis along coordinate axis `a`: kCylinderFacets flat facets around, each
// touching the true surface along its midline (its corners at radius / cos(pi / kCylinderFacets),
// 4.5 um outside it at 15 mm) and as long as the cylinder, two triangles each: LIGGGHTS's cost
// grows with the triangles (the 30 mm test's cylinder in rows 4 facets wide, 7,168 triangles, ran
// 2.7x slower than these 256). `base` is the centre of its bottom rim where it stands now.
constexpr int kCylinderFacets = 128;
std::vector<Facet> cylinder_facets(const Wall& wl, const Vec3& base, int a) {
  const int u = (a + 1) % 3, v = (a + 2) % 3;
  const double half = std::numbers::pi / kCylinderFacets, R = wl.radius / std::cos(half);
  auto around = [&](double theta, double r) {
    Vec3 q{};
    q[u] = r * std::cos(theta), q[v] = r * std::sin(theta);
    return q;
  };
  std::vector<Facet> out;
  for (int i = 0; i < kCylinderFacets; ++i) {
    const double t0 = 2 * half * i, t1 = 2 * half * (i + 1);
    const Vec3 q0 = around(t0, R), q1 = around(t1, R), outward = around(t0 + half, 1.0), top = wl.length * wl.normal;
    const Vec3 A = base + q0, B = base + q1, C = base + top + q1, D = base + top + q0;
    out.push_back({outward, {A, B, C}});
    out.push_back({outward, {A, C, D}});
  }
  return out;
}

// ASCII STL.
void write_stl(const std::string& path, const std::string& name, const std::vector<Facet>& facets) {
  ReplacedFile out(path);
  out << "solid " << name << "\n";
  for (const Facet& f : facets) {
    out << "  facet normal " << f.normal.x << " " << f.normal.y << " " << f.normal.z << "\n    outer loop\n";
    for (const Vec3& c : f.v) out << "      vertex " << fmt(c.x) << " " << fmt(c.y) << " " << fmt(c.z) << "\n";
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid " << name << "\n";
  if (!out) throw InputError("export: writing " + path + " failed");
  out.commit();
}

// The mesh of wall k (file wall_<k><suffix>.stl) in the mesh wall/gran fix, moving with the wall
// where it moves (fix move/mesh, linear).
void add_mesh(const World& w, const LiggghtsExportOptions& o, std::size_t k, const std::string& suffix,
              const std::vector<Facet>& facets, std::ostringstream& walls, std::vector<std::string>& mesh_ids,
              std::ostringstream& motions, LiggghtsExportSummary& sum) {
  namespace fs = std::filesystem;
  if (facets.empty()) return;
  const Wall& wl = w.walls[k];
  // appended piece by piece: GCC 12 warns (-Wrestrict, a false positive: its bug 105329) on
  // "literal" + std::string temporaries here
  std::string id = "m", file = "wall_";
  id.append(std::to_string(k)).append(suffix);
  file.append(std::to_string(k)).append(suffix).append(".stl");
  write_stl((fs::path(o.directory) / file).string(), wl.name + suffix, facets);
  walls << "# wall " << k << ": " << wl.name << suffix << "\nfix " << id << " all mesh/surface file " << file
        << " type " << wl.material + 1 << "\n";
  mesh_ids.push_back(id);
  const Vec3 vel = wl.motion.velocity_at(w.time);
  if (norm(vel) > 0.0)
    motions << "fix move_" << id << " all move/mesh mesh " << id << " linear " << fmt(vel.x) << " " << fmt(vel.y) << " "
            << fmt(vel.z) << "\n";
  sum.triangles += static_cast<int>(facets.size());
  ++sum.meshes;
}

}  // namespace

namespace {

// What LIGGGHTS cannot run as demcal does is refused; returns the pair style's model text.
std::string exportable_model(const World& w, const LiggghtsExportOptions& o, const std::string& what) {
  if (o.steps < 1 || o.chunk < 1) throw InputError(what + ": steps and chunk must be positive");
  const int nm = w.material_count();
  if (nm < 1) throw InputError(what + ": the state has no materials");
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b)
      if (w.interaction_given[a][b] && !w.interactions[a][b].tangential_damping)
        throw InputError(what + ": materials " + w.materials[a].name + " / " + w.materials[b].name +
                         " have tangential damping off; LIGGGHTS's hertz model always damps tangentially");
  return liggghts_model(w.contact_model, what);
}

// The LIGGGHTS box: the domain, shortened where a sink is a slab at one end of it, and along
// periodic axes `replicate` periods long.
void export_box(const World& w, const LiggghtsExportOptions& o, const std::string& what, Vec3& lo, Vec3& hi) {
  lo = w.domain.lo, hi = w.domain.hi;
  for (const SinkRegion& s : w.sinks) {
    bool done = false;
    for (int a = 0; a < 3 && !done; ++a) {
      if (w.domain.periodic[a]) continue;
      bool spans = true;
      for (int b = 0; b < 3; ++b)
        if (b != a && (s.lo[b] > w.domain.lo[b] || s.hi[b] < w.domain.hi[b])) spans = false;
      if (!spans) continue;
      if (s.lo[a] <= w.domain.lo[a] && s.hi[a] < w.domain.hi[a])
        lo[a] = std::max(lo[a], s.hi[a]), done = true;
      else if (s.hi[a] >= w.domain.hi[a] && s.lo[a] > w.domain.lo[a])
        hi[a] = std::min(hi[a], s.lo[a]), done = true;
    }
    if (!done)
      throw InputError(
          what + ": sink '" + s.name +
          "' is not a slab at one end of the domain; LIGGGHTS could only delete atoms there with extra fixes");
  }

  if (o.replicate < 1) throw InputError(what + ": replicate must be at least 1");
  for (int a = 0; a < 3; ++a)
    if (w.domain.periodic[a]) hi[a] = lo[a] + o.replicate * w.domain.length(a);
}

// A plate wall: its rectangles (the hole's rest, a closed gate as a mesh of its own) as STL meshes
// in (u, v) = axes (n+1)%3, (n+2)%3 of the box, clipped to the box along periodic axes (LIGGGHTS
// keeps mesh nodes inside a periodic box).
void export_plate(const World& w, const LiggghtsExportOptions& o, const std::string& what, const Vec3& lo,
                  const Vec3& hi, std::size_t k, std::ostringstream& walls, std::vector<std::string>& mesh_ids,
                  std::ostringstream& motions, LiggghtsExportSummary& sum) {
  const Wall& wl = w.walls[k];
  const std::string wname = "wall '" + wl.name + "'";
  const Vec3 p = wl.point + wl.motion.displacement(w.time);
  const int n = axis_of(wl.normal);
  // A plate: rectangles in (u, v) = axes (n+1)%3, (n+2)%3 of the box; clipped to the box along
  // periodic axes (LIGGGHTS keeps mesh nodes inside a periodic box).
  const Vec3 va = cross(wl.normal, wl.axis_u);
  const int ua = axis_of(wl.axis_u), vb = axis_of(va);
  if (ua < 0 || vb < 0) throw InputError(what + ": " + wname + " has an in-plane axis that is not a coordinate axis");
  auto extent = [&](int axis, double dir, double c0, double c1) {  // wall-local [c0, c1] as box coordinates
    double a = p[axis] + dir * c0, b = p[axis] + dir * c1;
    if (a > b) std::swap(a, b);
    if (w.domain.periodic[axis]) {  // the plate must cover the period; it then covers the replicated one
      if (a > w.domain.lo[axis] || b < w.domain.hi[axis])
        throw InputError(what + ": " + wname + " does not span the periodic " + std::string(1, "xyz"[axis]) +
                         " extent of the domain");
      a = lo[axis], b = hi[axis];
    }
    return std::array<double, 2>{a, b};
  };
  auto rect = [&](double u0, double u1, double v0, double v1) {  // in wall-local (axis_u, n x axis_u) coordinates
    std::array<std::array<double, 2>, 3> e{};
    e[ua] = extent(ua, wl.axis_u[ua], u0, u1);
    e[vb] = extent(vb, va[vb], v0, v1);
    const int u = (n + 1) % 3, v = (n + 2) % 3;
    return Rect{n, p[n], e[u][0], e[u][1], e[v][0], e[v][1]};
  };
  std::vector<Rect> solid, gate;
  if (!wl.has_hole) {
    solid.push_back(rect(-wl.half_u, wl.half_u, -wl.half_v, wl.half_v));
  } else {
    const double hu0 = std::max(-wl.half_u, wl.hole_center_u - wl.hole_half_u),
                 hu1 = std::min(wl.half_u, wl.hole_center_u + wl.hole_half_u);
    const double hv0 = std::max(-wl.half_v, wl.hole_center_v - wl.hole_half_v),
                 hv1 = std::min(wl.half_v, wl.hole_center_v + wl.hole_half_v);
    if (hu0 > -wl.half_u) solid.push_back(rect(-wl.half_u, hu0, -wl.half_v, wl.half_v));
    if (hu1 < wl.half_u) solid.push_back(rect(hu1, wl.half_u, -wl.half_v, wl.half_v));
    if (hv0 > -wl.half_v) solid.push_back(rect(hu0, hu1, -wl.half_v, hv0));
    if (hv1 < wl.half_v) solid.push_back(rect(hu0, hu1, hv1, wl.half_v));
    if (!(o.open_holes || wl.hole_open(w.time))) gate.push_back(rect(hu0, hu1, hv0, hv1));
  }
  add_mesh(w, o, k, "", rect_facets(solid), walls, mesh_ids, motions, sum);
  add_mesh(w, o, k, "_gate", rect_facets(gate), walls, mesh_ids, motions, sum);
}

// What of a wall's motion LIGGGHTS can run as demcal does over the deck's `run` seconds: none, or
// (a plate or cylinder, as a mesh) a constant velocity from now to past the run's end that keeps
// the mesh inside the box; anything else is refused. A wall removed during the run is refused too.
void check_motion(const Wall& wl, const World& w, double run, const Vec3& lo, const Vec3& hi, const std::string& what) {
  const std::string wname = "wall '" + wl.name + "'";
  const double t = w.time, end = t + run;
  if (wl.remove_time < kNever && wl.remove_time <= end)
    throw InputError(what + ": " + wname + " is removed at t = " + fmt(wl.remove_time) +
                     " s, within the deck's run; LIGGGHTS would keep it");
  const bool later = wl.motion.start > t && norm(wl.motion.velocity) > 0.0;
  const Vec3 vel = wl.motion.velocity_at(t);
  if (norm(vel) == 0.0 && !later) return;
  if (wl.kind == WallKind::Plane)
    throw InputError(what + ": " + wname + " moves; a plane is a primitive wall in LIGGGHTS, which cannot move it");
  if (later)
    throw InputError(what + ": " + wname + " moves from t = " + fmt(wl.motion.start) +
                     " s on; only a motion already under way at the exported time is exported");
  if (wl.motion.stop < end)
    throw InputError(what + ": " + wname + " moves until t = " + fmt(wl.motion.stop) +
                     " s, within the deck's run; only a motion lasting the whole run is exported");
  if (wl.kind == WallKind::Cylinder) {  // its ends, moved to the run's end, stay in the box
    const Vec3 p = wl.point + wl.motion.displacement(end);
    for (const Vec3& q : {p, p + wl.length * wl.normal})
      for (int a = 0; a < 3; ++a)
        if (a == axis_of(wl.normal) && (q[a] < lo[a] || q[a] > hi[a]))
          throw InputError(what + ": " + wname + " leaves the box during the deck's run; export fewer steps");
  }
}

// The wall fixes: primitive planes, and every plate's and cylinder's meshes in the one mesh
// wall/gran fix, a moving mesh with its move/mesh fix after it.
std::string export_walls(const World& w, const LiggghtsExportOptions& o, const std::string& what, const Vec3& lo,
                         const Vec3& hi, const std::string& kModel, LiggghtsExportSummary& sum) {
  std::ostringstream walls, motions;
  std::vector<std::string> mesh_ids;
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& wl = w.walls[k];
    if (!wl.active(w.time)) continue;
    const std::string wname = "wall '" + wl.name + "'";
    check_motion(wl, w, static_cast<double>(o.steps) * w.dt, lo, hi, what);
    const Vec3 p = wl.point + wl.motion.displacement(w.time);
    const int n = axis_of(wl.normal);
    if (n < 0)
      throw InputError(what + ": " + wname +
                       (wl.kind == WallKind::Cylinder ? " has an axis that is not a coordinate axis"
                                                      : " is not normal to a coordinate axis"));
    if (wl.kind == WallKind::Plane) {
      walls << "# wall " << k << ": " << wl.name << "\nfix w" << k << " all wall/gran " << kModel << " primitive type "
            << wl.material + 1 << " "
            << "xyz"[n] << "plane " << fmt(p[n]) << "\n";
      ++sum.primitive_walls;
    } else if (wl.kind == WallKind::Cylinder) {
      for (int a = 0; a < 3; ++a)
        if (w.domain.periodic[a])
          throw InputError(what + ": " + wname + " is a cylinder in a domain periodic along " +
                           std::string(1, "xyz"[a]) + "; only a non-periodic domain's cylinders are exported");
      add_mesh(w, o, k, "", cylinder_facets(wl, p, n), walls, mesh_ids, motions, sum);
    } else {
      export_plate(w, o, what, lo, hi, k, walls, mesh_ids, motions, sum);
    }
  }
  if (!mesh_ids.empty()) {  // LIGGGHTS 3.8 takes one mesh wall/gran fix: every mesh goes in it
    walls << "fix meshwalls all wall/gran " << kModel << " mesh n_meshes " << mesh_ids.size() << " meshes";
    for (const auto& id : mesh_ids) walls << " " << id;
    walls << "\n" << motions.str();
  }
  return walls.str();
}

// data.demcal: the atoms, wrapped into the box along periodic axes (and copied `replicate` times);
// any already past a sink face is left out.
void export_atoms(const World& w, const LiggghtsExportOptions& o, const Vec3& lo, const Vec3& hi,
                  LiggghtsExportSummary& sum) {
  namespace fs = std::filesystem;
  const int nm = w.material_count();
  const Particles& P = w.particles;
  std::ostringstream atoms, vels;
  std::array<int, 3> reps{1, 1, 1};
  for (int a = 0; a < 3; ++a)
    if (w.domain.periodic[a]) reps[a] = o.replicate;
  for (int ra = 0; ra < reps[0]; ++ra)
    for (int rb = 0; rb < reps[1]; ++rb)
      for (int rc = 0; rc < reps[2]; ++rc)
        for (std::size_t i = 0; i < P.size(); ++i) {
          Vec3 x = P.x[i];
          const int copy[3] = {ra, rb, rc};
          bool inside = true;
          for (int a = 0; a < 3; ++a) {
            if (w.domain.periodic[a]) {
              const double L = w.domain.length(a);
              x[a] -= L * std::floor((x[a] - w.domain.lo[a]) / L);
              if (x[a] >= w.domain.hi[a]) x[a] = w.domain.lo[a];
              x[a] += copy[a] * L;
            } else if (x[a] < lo[a] || x[a] > hi[a]) {
              inside = false;
            }
          }
          if (!inside) {
            ++sum.left_out;
            continue;
          }
          const int m = P.material[i];
          ++sum.atoms;
          atoms << sum.atoms << " " << m + 1 << " " << fmt(2.0 * P.radius[i]) << " " << fmt(w.materials[m].density)
                << " " << fmt(x.x) << " " << fmt(x.y) << " " << fmt(x.z) << "\n";
          vels << sum.atoms << " " << fmt(P.v[i].x) << " " << fmt(P.v[i].y) << " " << fmt(P.v[i].z) << " "
               << fmt(P.omega[i].x) << " " << fmt(P.omega[i].y) << " " << fmt(P.omega[i].z) << "\n";
        }
  {
    const std::string path = (fs::path(o.directory) / "data.demcal").string();
    ReplacedFile d(path);
    d << "LIGGGHTS data file written by demcal " DEMCAL_VERSION " from " << (o.source.empty() ? "a World" : o.source)
      << " at t = " << fmt(w.time) << " s\n\n"
      << sum.atoms << " atoms\n"
      << nm << " atom types\n\n";
    for (int a = 0; a < 3; ++a)
      d << fmt(lo[a]) << " " << fmt(hi[a]) << " "
        << "xyz"[a] << "lo "
        << "xyz"[a] << "hi\n";
    d << "\nAtoms\n\n" << atoms.str() << "\nVelocities\n\n" << vels.str();
    d.commit();
  }
}

// The materials' fixes: per type (E, nu) and per pair (restitution, friction, rolling friction).
std::string material_fixes(const World& w) {
  const int nm = w.material_count();
  std::ostringstream deck;
  bool hard = false;  // LIGGGHTS refuses E > 1e9 Pa in SI units unless told
  for (const Material& m : w.materials) hard = hard || m.youngs_modulus > 1e9;
  if (hard) deck << "hard_particles  yes\n";
  int fix_no = 0;
  auto per_type = [&](const char* name, auto get) {
    deck << "fix mat" << ++fix_no << " all property/global " << name << " peratomtype";
    for (int a = 0; a < nm; ++a) deck << " " << fmt(get(w.materials[a]));
    deck << "\n";
  };
  per_type("youngsModulus", [](const Material& m) { return m.youngs_modulus; });
  per_type("poissonsRatio", [](const Material& m) { return m.poisson_ratio; });
  auto per_pair = [&](const char* name, auto get) {
    deck << "fix mat" << ++fix_no << " all property/global " << name << " peratomtypepair " << nm;
    for (int a = 0; a < nm; ++a)
      for (int b = 0; b < nm; ++b) deck << " " << fmt(get(w.interactions[a][b]));
    deck << "\n";
  };
  per_pair("coefficientRestitution", [](const Interaction& i) { return i.restitution; });
  per_pair("coefficientFriction", [](const Interaction& i) { return i.friction; });
  per_pair("coefficientRollingFriction", [](const Interaction& i) { return i.rolling_friction; });
  deck << "# atom types = demcal materials:";
  for (int a = 0; a < nm; ++a) deck << " " << a + 1 << " " << w.materials[a].name;
  return deck.str();
}

// in.demcal: the deck that reads data.demcal and runs `steps` in chunks.
std::string liggghts_deck(const World& w, const LiggghtsExportOptions& o, const std::string& what, const Vec3& lo,
                          const Vec3& hi, const std::string& kModel, const std::string& walls,
                          const LiggghtsExportSummary& sum) {
  const Particles& P = w.particles;
  const double skin = o.skin > 0 ? o.skin : w.skin;
  if (!(skin > 0)) throw InputError(what + ": the state has no neighbour skin yet; give --skin");
  if (!(w.dt > 0)) throw InputError(what + ": the state has no time step");
  // Processors split along the longest extent of the particles (the anchor deck's "* 1 1"), not
  // of the box, which may be mostly empty space above a layer.
  Vec3 plo = hi, phi = lo;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (int a = 0; a < 3; ++a) plo[a] = std::min(plo[a], P.x[i][a]), phi[a] = std::max(phi[a], P.x[i][a]);
  int split = 0;
  for (int a = 1; a < 3; ++a)
    if (phi[a] - plo[a] > phi[split] - plo[split]) split = a;
  std::ostringstream deck;
  deck << "# LIGGGHTS 3.8 input written by demcal " DEMCAL_VERSION " (demcal export --liggghts)\n"
       << "# from " << (o.source.empty() ? std::string("a World") : o.source) << " at t = " << fmt(w.time)
       << " s: " << sum.atoms << " atoms" << (o.open_holes ? ", holes opened" : "")
       << (o.replicate > 1 ? ", the particles copied " + std::to_string(o.replicate) + " times along each periodic axis"
                           : "")
       << ".\n"
       << "# Runs " << o.steps << " steps in chunks of " << o.chunk
       << " (one \"Loop time\" line each). Contact histories start afresh.\n"
       << "# Run: liggghts -in in.demcal   or   mpirun -np 2 liggghts -in in.demcal\n\n"
       << "atom_style      granular\natom_modify     map array\n"
       << "boundary        " << (w.domain.periodic[0] ? "p" : "f") << " " << (w.domain.periodic[1] ? "p" : "f") << " "
       << (w.domain.periodic[2] ? "p" : "f") << "\n"
       << "newton          off\ncommunicate     single vel yes\nunits           si\n"
       << "processors      "
       << (split == 0   ? "* 1 1"
           : split == 1 ? "1 * 1"
                        : "1 1 *")
       << "\n"
       << "read_data       data.demcal\n"
       << "neighbor        " << fmt(skin) << " bin\nneigh_modify    delay 0\n\n";
  deck << material_fixes(w);
  deck << "\n\npair_style gran " << kModel << "\npair_coeff * *\ntimestep " << fmt(w.dt) << "\n";
  const double g = norm(w.settings.gravity);
  if (g > 0)
    deck << "fix gravi all gravity " << fmt(g) << " vector " << fmt(w.settings.gravity.x / g) << " "
         << fmt(w.settings.gravity.y / g) << " " << fmt(w.settings.gravity.z / g) << "\n";
  deck << "\n"
       << walls << "\nfix integr all nve/sphere\n\n"
       << "thermo_style    custom step atoms ke cpu\nthermo_modify   lost ignore norm no\nthermo          " << o.chunk
       << "\n"
       << "run 0\n"
       << "variable chunks loop " << (o.steps + o.chunk - 1) / o.chunk << "\n"
       << "label chunk\nrun " << o.chunk << " pre no post no\nnext chunks\njump SELF chunk\n"
       << "print \"DEMCAL_EXPORT done\"\n";
  return deck.str();
}

}  // namespace

LiggghtsExportSummary export_liggghts(const World& w, const LiggghtsExportOptions& o) {
  namespace fs = std::filesystem;
  const std::string what = "export --liggghts" + (o.source.empty() ? std::string() : " of " + o.source);
  const std::string kModel = exportable_model(w, o, what);
  Vec3 lo, hi;
  export_box(w, o, what, lo, hi);
  fs::create_directories(o.directory);
  LiggghtsExportSummary sum;
  sum.atom_types = w.material_count();
  const std::string walls = export_walls(w, o, what, lo, hi, kModel, sum);
  export_atoms(w, o, lo, hi, sum);
  const std::string path = (fs::path(o.directory) / "in.demcal").string();
  replace_file(path, liggghts_deck(w, o, what, lo, hi, kModel, walls, sum));
  return sum;
}

}  // namespace demcal::io
