// SPDX-License-Identifier: GPL-3.0-or-later
// Walls: infinite plane, finite rectangular plate with an optional rectangular hole that opens at
// a scheduled time (the trapdoor gate), and the inner surface of a finite cylinder (the lifting
// cylinder). Every wall can move with a prescribed piecewise-constant velocity and be removed at a
// scheduled time. A wall is elastic with its own material (LIGGGHTS primitive-wall convention) and
// interacts with the same contact law as particle pairs.
//
// Contact geometry is the closest point of the wall's solid surface to the sphere centre, so edges
// and corners (the rim of a lifting cylinder, the edges of an open gate) are handled exactly. The
// infinite plane is one-sided (its normal points into the domain: a centre behind it is a deep
// overlap and trips the stability guard); plates and cylinders are two-sided thin shells.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace demcal {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

enum class WallKind { Plane, Plate, Cylinder };

// Displacement(t) = velocity * (clamp(t, start, stop) - start).
struct WallMotion {
  Vec3 velocity{};
  double start = 0.0;
  double stop = kNever;

  Vec3 displacement(double t) const {
    if (t <= start) return {};
    const double tt = (t < stop ? t : stop) - start;
    return tt * velocity;
  }
  Vec3 velocity_at(double t) const { return (t >= start && t < stop) ? velocity : Vec3{}; }
};

struct Wall {
  std::string name;
  WallKind kind = WallKind::Plane;
  int material = 0;

  // Plane: a point on it and the unit normal pointing into the domain.
  // Plate: the centre, the unit normal, the in-plane unit axis u (v = n x u), half extents.
  // Cylinder: the centre of the bottom rim, the unit axis, radius and length along the axis.
  Vec3 point{};
  Vec3 normal{0, 0, 1};
  Vec3 axis_u{1, 0, 0};
  double half_u = 0.0, half_v = 0.0;
  bool has_hole = false;
  double hole_center_u = 0.0, hole_center_v = 0.0, hole_half_u = 0.0, hole_half_v = 0.0;
  double hole_open_time = kNever;  // the hole is solid (gate closed) before this time
  double radius = 0.0, length = 0.0;

  WallMotion motion;
  double remove_time = kNever;  // the wall stops existing at this time

  bool active(double t) const { return t < remove_time; }
  bool hole_open(double t) const { return has_hole && t >= hole_open_time; }
};

// Result of the closest-point query: unit normal from the wall to the centre and the overlap.
struct WallTouch {
  Vec3 n;
  double overlap;  // r - distance; > 0 means contact
};

// Closest-point contact of a sphere (centre c, radius r) with wall w displaced by `offset`.
// Inline: it runs for every wall candidate at every step.
namespace detail {

inline WallTouch from_closest_point(const Vec3& c, const Vec3& q, double r, const Vec3& fallback_normal) {
  const Vec3 d = c - q;
  const double dist = norm(d);
  if (dist <= 0.0) return {fallback_normal, r};
  return {(1.0 / dist) * d, r - dist};
}

}  // namespace detail

inline WallTouch wall_touch(const Wall& w, const Vec3& offset, bool hole_open, const Vec3& c, double r) {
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
          if (m == to_lo_u)
            cu = lo_u;
          else if (m == to_hi_u)
            cu = hi_u;
          else if (m == to_lo_v)
            cv = lo_v;
          else
            cv = hi_v;
        }
      }
      const Vec3 q = p + cu * w.axis_u + cv * v_axis;
      const Vec3 side = dot(rel, w.normal) >= 0.0 ? w.normal : -w.normal;
      return detail::from_closest_point(c, q, r, side);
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
      return detail::from_closest_point(c, q, r, rr < w.radius ? -e : e);
    }
  }
  return {w.normal, -kNever};
}

// Helpers that build the usual geometries.
Wall make_plane(std::string name, Vec3 point, Vec3 normal, int material);
Wall make_plate(std::string name, Vec3 center, Vec3 normal, Vec3 axis_u, double half_u, double half_v, int material);
Wall make_cylinder(std::string name, Vec3 base_center, Vec3 axis, double radius, double length, int material);
// Up to six inward-facing planes of an axis-aligned box; `open_top` leaves out z = hi and
// `open_bottom` z = lo (for a floor made of plates, as in the trapdoor box).
std::vector<Wall> make_box(const std::string& name, Vec3 lo, Vec3 hi, int material, bool open_top,
                           bool open_bottom = false);

}  // namespace demcal
