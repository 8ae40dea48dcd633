#include "walls/wall.hpp"

#include <algorithm>
#include <cmath>

namespace demcal {

namespace {

Vec3 unit(Vec3 a) { return (1.0 / norm(a)) * a; }

WallTouch from_closest_point(const Vec3& c, const Vec3& q, double r, const Vec3& fallback_normal) {
  const Vec3 d = c - q;
  const double dist = norm(d);
  if (dist <= 0.0) return {fallback_normal, r};
  return {(1.0 / dist) * d, r - dist};
}

}  // namespace

WallTouch wall_touch(const Wall& w, const Vec3& offset, bool hole_open, const Vec3& c, double r) {
  const Vec3 p = w.point + offset;
  switch (w.kind) {
    case WallKind::Plane: {
      const double d = dot(c - p, w.normal);
      return {w.normal, r - d};
    }
    case WallKind::Plate: {
      const Vec3 rel = c - p;
      const Vec3 v_axis = cross(w.normal, w.axis_u);
      double cu = std::clamp(dot(rel, w.axis_u), -w.half_u, w.half_u);
      double cv = std::clamp(dot(rel, v_axis), -w.half_v, w.half_v);
      if (hole_open) {
        const double lo_u = w.hole_center_u - w.hole_half_u, hi_u = w.hole_center_u + w.hole_half_u;
        const double lo_v = w.hole_center_v - w.hole_half_v, hi_v = w.hole_center_v + w.hole_half_v;
        if (cu > lo_u && cu < hi_u && cv > lo_v && cv < hi_v) {
          // Inside the opening: the nearest solid point lies on the hole's rim.
          const double to_lo_u = cu - lo_u, to_hi_u = hi_u - cu, to_lo_v = cv - lo_v, to_hi_v = hi_v - cv;
          const double m = std::min({to_lo_u, to_hi_u, to_lo_v, to_hi_v});
          if (m == to_lo_u) cu = lo_u;
          else if (m == to_hi_u) cu = hi_u;
          else if (m == to_lo_v) cv = lo_v;
          else cv = hi_v;
        }
      }
      const Vec3 q = p + cu * w.axis_u + cv * v_axis;
      const Vec3 side = dot(rel, w.normal) >= 0.0 ? w.normal : -w.normal;
      return from_closest_point(c, q, r, side);
    }
    case WallKind::Cylinder: {
      const Vec3 rel = c - p;
      const double h = dot(rel, w.normal);
      const Vec3 radial = rel - h * w.normal;
      const double rr = norm(radial);
      if (rr <= 0.0) return {w.normal, -kNever};  // on the axis: far from a shell of radius >= r
      const Vec3 e = (1.0 / rr) * radial;
      const double hc = std::clamp(h, 0.0, w.length);
      const Vec3 q = p + hc * w.normal + w.radius * e;
      return from_closest_point(c, q, r, rr < w.radius ? -e : e);
    }
  }
  return {w.normal, -kNever};
}

Wall make_plane(std::string name, Vec3 point, Vec3 normal, int material) {
  Wall w;
  w.name = std::move(name);
  w.kind = WallKind::Plane;
  w.point = point;
  w.normal = unit(normal);
  w.material = material;
  return w;
}

Wall make_plate(std::string name, Vec3 center, Vec3 normal, Vec3 axis_u, double half_u, double half_v,
                int material) {
  Wall w;
  w.name = std::move(name);
  w.kind = WallKind::Plate;
  w.point = center;
  w.normal = unit(normal);
  // Remove any normal component so that (u, v, n) is orthonormal.
  w.axis_u = unit(axis_u - dot(axis_u, w.normal) * w.normal);
  w.half_u = half_u;
  w.half_v = half_v;
  w.material = material;
  return w;
}

Wall make_cylinder(std::string name, Vec3 base_center, Vec3 axis, double radius, double length, int material) {
  Wall w;
  w.name = std::move(name);
  w.kind = WallKind::Cylinder;
  w.point = base_center;
  w.normal = unit(axis);
  w.radius = radius;
  w.length = length;
  w.material = material;
  return w;
}

std::vector<Wall> make_box(const std::string& name, Vec3 lo, Vec3 hi, int material, bool open_top,
                           bool open_bottom) {
  std::vector<Wall> walls;
  walls.push_back(make_plane(name + ".xlo", lo, {1, 0, 0}, material));
  walls.push_back(make_plane(name + ".xhi", hi, {-1, 0, 0}, material));
  walls.push_back(make_plane(name + ".ylo", lo, {0, 1, 0}, material));
  walls.push_back(make_plane(name + ".yhi", hi, {0, -1, 0}, material));
  if (!open_bottom) walls.push_back(make_plane(name + ".zlo", lo, {0, 0, 1}, material));
  if (!open_top) walls.push_back(make_plane(name + ".zhi", hi, {0, 0, -1}, material));
  return walls;
}

}  // namespace demcal
