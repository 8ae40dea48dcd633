// SPDX-License-Identifier: GPL-3.0-or-later
// Particle state as a structure of arrays: one contiguous array per quantity, indexed by the
// particle's current slot. Slots are permuted by spatial sorting and compacted on removal; the
// stable identity of a particle is its id.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace demcal {

struct Particles {
  std::vector<std::int64_t> id;     // stable identity, unique, never reused
  std::vector<int> material;        // index into the material table
  std::vector<double> radius;       // m
  std::vector<double> mass;         // kg
  std::vector<double> inv_mass;     // 1/kg
  std::vector<double> inv_inertia;  // 1/(kg m^2), solid sphere I = 0.4 m R^2
  std::vector<Vec3> x;              // position, m (never wrapped, also for periodic axes)
  std::vector<Vec3> v;              // velocity, m/s
  std::vector<Vec3> omega;          // angular velocity, rad/s
  std::vector<Vec3> force;          // N
  std::vector<Vec3> torque;         // N m
  std::vector<Vec3> x_origin;       // reference position for displacement output

  std::size_t size() const { return id.size(); }
  double max_radius() const {
    double r = 0.0;
    for (double q : radius) r = q > r ? q : r;
    return r;
  }

  void resize(std::size_t n) {
    id.resize(n);
    material.resize(n);
    radius.resize(n);
    mass.resize(n);
    inv_mass.resize(n);
    inv_inertia.resize(n);
    x.resize(n);
    v.resize(n);
    omega.resize(n);
    force.resize(n);
    torque.resize(n);
    x_origin.resize(n);
  }

  // Applies f(name, array) to every per-particle array: the one list that permutation, compaction
  // and checkpoints go through, so a new array cannot be forgotten by any of them.
  template <class F>
  void for_each_named(F&& f) {
    visit(*this, f);
  }
  template <class F>
  void for_each_named(F&& f) const {
    visit(*this, f);
  }
  template <class F>
  void for_each_array(F&& f) {
    for_each_named([&](const char*, auto& a) { f(a); });
  }

 private:
  template <class Self, class F>
  static void visit(Self& p, F& f) {
    f("id", p.id);
    f("material", p.material);
    f("radius", p.radius);
    f("mass", p.mass);
    f("inv_mass", p.inv_mass);
    f("inv_inertia", p.inv_inertia);
    f("x", p.x);
    f("v", p.v);
    f("omega", p.omega);
    f("force", p.force);
    f("torque", p.torque);
    f("x_origin", p.x_origin);
  }
};

}  // namespace demcal
