// SPDX-License-Identifier: GPL-3.0-or-later
#include "walls/wall.hpp"

#include <algorithm>
#include <cmath>

namespace demcal {

namespace {

Vec3 unit(Vec3 a) { return (1.0 / norm(a)) * a; }

}  // namespace

Wall make_plane(std::string name, Vec3 point, Vec3 normal, int material) {
  Wall w;
  w.name = std::move(name);
  w.kind = WallKind::Plane;
  w.point = point;
  w.normal = unit(normal);
  w.material = material;
  return w;
}

Wall make_plate(std::string name, Vec3 center, Vec3 normal, Vec3 axis_u, double half_u, double half_v, int material) {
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

std::vector<Wall> make_box(const std::string& name, Vec3 lo, Vec3 hi, int material, bool open_top, bool open_bottom) {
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
