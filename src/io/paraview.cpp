// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/paraview.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "core/error.hpp"
#include "core/replaced_file.hpp"
#include "sim/contacts.hpp"
#include "version.hpp"

namespace demcal::io {

namespace {

// A rectangle centred at c with half extents a (along u) and b (along v), clipped to the box
// [lo, hi] (one face's half-space at a time, Sutherland-Hodgman) and drawn as a fan of triangles:
// a plane, or a plate longer than a periodic slab is thick, ends at the domain's faces.
void rectangle(WallSurfaces& s, int wall, const Vec3& c, const Vec3& u, const Vec3& v, double a, double b,
               const Vec3& lo, const Vec3& hi) {
  if (!(a > 0) || !(b > 0)) return;
  std::vector<Vec3> poly{c - a * u - b * v, c + a * u - b * v, c + a * u + b * v, c - a * u + b * v};
  for (int axis = 0; axis < 3 && poly.size() >= 3; ++axis)
    for (const double side : {-1.0, 1.0}) {  // keep side * (p[axis] - bound) <= 0
      const double bound = side < 0 ? lo[axis] : hi[axis];
      const double tol = 1e-12 * std::max(1.0, std::fabs(bound));
      const auto out = [&](const Vec3& q) { return side * (q[axis] - bound) > tol; };
      std::vector<Vec3> kept;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec3 &p = poly[i], &q = poly[(i + 1) % poly.size()];
        if (!out(p)) kept.push_back(p);
        if (out(p) != out(q)) kept.push_back(p + ((bound - p[axis]) / (q[axis] - p[axis])) * (q - p));
      }
      poly = std::move(kept);
      if (poly.size() < 3) break;
    }
  if (poly.size() < 3) return;  // the rectangle lies outside the domain
  const auto base = static_cast<std::int64_t>(s.points.size());
  s.points.insert(s.points.end(), poly.begin(), poly.end());
  for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
    for (std::int64_t t : {std::int64_t{0}, static_cast<std::int64_t>(k), static_cast<std::int64_t>(k + 1)})
      s.triangles.push_back(base + t);
    s.wall.push_back(wall);
  }
}

// Any unit vector perpendicular to the unit vector n.
Vec3 perpendicular(const Vec3& n) {
  const Vec3 a = std::fabs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 p = a - dot(a, n) * n;
  return (1.0 / norm(p)) * p;
}

}  // namespace

WallSurfaces wall_surfaces(const World& w) {
  WallSurfaces s;
  const Vec3 mid = 0.5 * (w.domain.lo + w.domain.hi);
  const double reach = 0.5 * norm(w.domain.hi - w.domain.lo);  // every point of the domain within reach of mid
  const Vec3 &lo = w.domain.lo, &hi = w.domain.hi;
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& wall = w.walls[k];
    if (!wall.active(w.time)) continue;
    const int id = static_cast<int>(k);
    const Vec3 p = wall.point + wall.motion.displacement(w.time);
    switch (wall.kind) {
      case WallKind::Plane: {  // a square around the domain's centre, clipped to the domain
        const Vec3 u = perpendicular(wall.normal), v = cross(wall.normal, u);
        rectangle(s, id, mid - dot(mid - p, wall.normal) * wall.normal, u, v, reach, reach, lo, hi);
        break;
      }
      case WallKind::Plate: {
        const Vec3 u = wall.axis_u, v = cross(wall.normal, u);
        if (!wall.hole_open(w.time)) {
          rectangle(s, id, p, u, v, wall.half_u, wall.half_v, lo, hi);
          break;
        }
        // the plate around its open hole: strips left and right of it, then below and above it
        const double u0 = -wall.half_u, u1 = wall.half_u, v0 = -wall.half_v, v1 = wall.half_v;
        const double hu0 = std::max(u0, wall.hole_center_u - wall.hole_half_u),
                     hu1 = std::min(u1, wall.hole_center_u + wall.hole_half_u),
                     hv0 = std::max(v0, wall.hole_center_v - wall.hole_half_v),
                     hv1 = std::min(v1, wall.hole_center_v + wall.hole_half_v);
        const auto box = [&](double a0, double a1, double b0, double b1) {
          rectangle(s, id, p + (0.5 * (a0 + a1)) * u + (0.5 * (b0 + b1)) * v, u, v, 0.5 * (a1 - a0), 0.5 * (b1 - b0),
                    lo, hi);
        };
        box(u0, hu0, v0, v1);
        box(hu1, u1, v0, v1);
        box(hu0, hu1, v0, hv0);
        box(hu0, hu1, hv1, v1);
        break;
      }
      case WallKind::Cylinder: {  // the side surface, 48 facets around the axis
        constexpr int kFacets = 48;
        const Vec3 a = wall.normal, e1 = perpendicular(a), e2 = cross(a, e1);
        const auto base = static_cast<std::int64_t>(s.points.size());
        for (int i = 0; i < kFacets; ++i) {
          const double phi = 2 * M_PI * i / kFacets;
          const Vec3 r = wall.radius * (std::cos(phi) * e1 + std::sin(phi) * e2);
          s.points.push_back(p + r);
          s.points.push_back(p + r + wall.length * a);
        }
        for (int i = 0; i < kFacets; ++i) {
          const std::int64_t b0 = base + 2 * i, t0 = b0 + 1, b1 = base + 2 * ((i + 1) % kFacets), t1 = b1 + 1;
          for (std::int64_t t : {b0, b1, t1, b0, t1, t0}) s.triangles.push_back(t);
          s.wall.push_back(id), s.wall.push_back(id);
        }
        break;
      }
    }
  }
  return s;
}

ForceChains force_chains(const World& w) {
  ForceChains f;
  std::unordered_map<std::int64_t, std::size_t> slot;
  for (std::size_t i = 0; i < w.particles.size(); ++i) slot[w.particles.id[i]] = i;
  for (const ContactRecord& c : collect_contacts(w)) {
    if (c.id_j < 0) continue;  // a wall contact: not part of the grain network
    const std::size_t i = slot.at(c.id_i), j = slot.at(c.id_j);
    const Vec3& xi = w.particles.x[i];
    // the partner's centre along the contact normal (j -> i): right across a periodic boundary too
    const double d = w.particles.radius[i] + w.particles.radius[j] - c.overlap;
    f.ends.push_back(xi);
    f.ends.push_back(xi - d * c.normal);
    f.normal_force.push_back(c.normal_force);
  }
  return f;
}

std::map<std::string, std::vector<double>> strain_node_fields(const measure::StrainField& e) {
  return {{"exx", e.exx},
          {"ezz", e.ezz},
          {"exz", e.exz},
          {"volumetric", e.volumetric},
          {"max_shear", e.max_shear},
          {"strain_valid", std::vector<double>(e.valid.begin(), e.valid.end())}};
}

GridSeriesWriter::GridSeriesWriter(std::string stem, bool live) : stem_(std::move(stem)), live_(live) {
  H5File f(stem_ + ".h5", H5File::Mode::Create);
  f.set_attr("/", "code_version", std::string(DEMCAL_VERSION));
  f.close();
}

void GridSeriesWriter::write(double time, const measure::DisplacementGrid& g,
                             const std::map<std::string, std::vector<double>>& extra) {
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.nz;
  if (g.u.size() != n || g.w.size() != n) throw InputError("GridSeriesWriter: the grid's fields do not match its size");
  if (!frames_.empty() && frames_.back().time == time) frames_.pop_back();
  char name[32];
  std::snprintf(name, sizeof name, "/frame_%06d", count());
  Frame fr{name, time, g.nx, g.nz, g.x0, g.z0, g.dx, g.dz, {}};
  H5File f(stem_ + ".h5", H5File::Mode::ReadWrite);  // a replaced frame's datasets are overwritten
  const auto put = [&](const std::string& field, const std::vector<double>& v) {
    if (v.size() != n) throw InputError("GridSeriesWriter: field " + field + " does not match the grid");
    f.write(fr.group + "/" + field, v);
    fr.fields.push_back(field);
  };
  std::vector<double> valid(g.valid.begin(), g.valid.end());
  std::vector<Vec3> disp(n);
  for (std::size_t k = 0; k < n; ++k) disp[k] = {g.u[k], 0.0, g.w[k]};
  f.write(fr.group + "/displacement", disp);
  put("u", g.u), put("w", g.w), put("valid", valid);
  for (const auto& [k, v] : extra) put(k, v);
  f.set_attr(fr.group, "time", time);
  f.close();
  frames_.push_back(std::move(fr));
  if (live_) write_xdmf();
}

void GridSeriesWriter::write_xdmf() const {
  const std::string file = std::filesystem::path(stem_ + ".h5").filename().string();
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"grid\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const Frame& fr : frames_) {
    // 3DCoRectMesh orders everything z, y, x: nz x 1 x nx nodes in the x-z plane at y = 0
    o << "   <Grid Name=\"" << fr.group.substr(1) << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << fr.time << "\"/>\n"
      << "    <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << fr.nz << " 1 " << fr.nx << "\"/>\n"
      << "    <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      << "     <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << fr.z0 << " 0 "
      << fr.x0 << "</DataItem>\n"
      << "     <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << fr.dz << " 1 "
      << fr.dx << "</DataItem>\n"
      << "    </Geometry>\n"
      << "    <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << "     <DataItem Dimensions=\"" << fr.nz << " 1 " << fr.nx
      << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":" << fr.group
      << "/displacement</DataItem>\n"
      << "    </Attribute>\n";
    for (const std::string& field : fr.fields)
      o << "    <Attribute Name=\"" << field << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "     <DataItem Dimensions=\"" << fr.nz << " 1 " << fr.nx
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":" << fr.group << "/" << field
        << "</DataItem>\n"
        << "    </Attribute>\n";
    o << "   </Grid>\n";
  }
  o << "  </Grid>\n </Domain>\n</Xdmf>\n";
  replace_file(xdmf_path(), o.str());
}

}  // namespace demcal::io
