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
WallTouch wall_touch(const Wall& w, const Vec3& offset, bool hole_open, const Vec3& c, double r);

// Helpers that build the usual geometries.
Wall make_plane(std::string name, Vec3 point, Vec3 normal, int material);
Wall make_plate(std::string name, Vec3 center, Vec3 normal, Vec3 axis_u, double half_u, double half_v,
                int material);
Wall make_cylinder(std::string name, Vec3 base_center, Vec3 axis, double radius, double length, int material);
// Up to six inward-facing planes of an axis-aligned box; `open_top` leaves out z = hi and
// `open_bottom` z = lo (for a floor made of plates, as in the trapdoor box).
std::vector<Wall> make_box(const std::string& name, Vec3 lo, Vec3 hi, int material, bool open_top,
                           bool open_bottom = false);

}  // namespace demcal
