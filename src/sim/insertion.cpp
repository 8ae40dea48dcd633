// SPDX-License-Identifier: GPL-3.0-or-later
#include "sim/insertion.hpp"

#include "core/memory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"

namespace demcal {

double SizeDistribution::smallest() const {
  return is_table() ? *std::min_element(table_diameter.begin(), table_diameter.end()) : d_min;
}
double SizeDistribution::largest() const {
  return is_table() ? *std::max_element(table_diameter.begin(), table_diameter.end()) : d_max;
}

void SizeDistribution::validate(const std::string& where) const {
  if (is_table()) {
    if (table_diameter.size() != table_mass_fraction.size())
      throw InputError(where + ": " + std::to_string(table_diameter.size()) + " diameters but " +
                       std::to_string(table_mass_fraction.size()) + " mass fractions");
    double sum = 0.0;
    for (std::size_t k = 0; k < table_diameter.size(); ++k) {
      if (!(table_diameter[k] > 0.0))
        throw InputError(where + ": diameter " + std::to_string(table_diameter[k]) + " must be > 0");
      if (!(table_mass_fraction[k] >= 0.0)) throw InputError(where + ": mass fraction must be >= 0");
      sum += table_mass_fraction[k];
    }
    if (std::fabs(sum - 1.0) > 1e-3)
      throw InputError(where + ": mass fractions sum to " + std::to_string(sum) + ", expected 1");
  } else if (!(d_min > 0.0 && d_max >= d_min)) {
    throw InputError(where + ": need 0 < d_min <= d_max (got d_min " + std::to_string(d_min) + ", d_max " +
                     std::to_string(d_max) + ")");
  }
}

double SizeDistribution::sample(std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (!is_table()) return d_min + (d_max - d_min) * u(rng);
  // Number fraction of size k is proportional to its mass fraction / d^3.
  std::vector<double> w(table_diameter.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    w[k] = table_mass_fraction[k] / std::pow(table_diameter[k], 3);
    sum += w[k];
  }
  double pick = u(rng) * sum;
  for (std::size_t k = 0; k < w.size(); ++k) {
    pick -= w[k];
    if (pick <= 0.0) return table_diameter[k];
  }
  return table_diameter.back();
}

double InsertRegion::volume() const {
  if (shape == RegionShape::Box) return (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
  return M_PI * radius * radius * (hi.z - lo.z);
}

namespace {

// Hash grid of placed spheres for overlap queries.
struct Grid {
  double cell;
  std::unordered_map<long long, std::vector<int>> bins;
  long long key(int a, int b, int c) const {
    return ((long long)a * 73856093LL) ^ ((long long)b * 19349663LL) ^ ((long long)c * 83492791LL);
  }
  void cell_of(const Vec3& p, int& a, int& b, int& c) const {
    a = (int)std::floor(p.x / cell);
    b = (int)std::floor(p.y / cell);
    c = (int)std::floor(p.z / cell);
  }
};

}  // namespace

void check_solid_volume_fits(const InsertSpec& spec) {
  const double region = spec.region.volume();
  if (spec.count <= 0 && spec.solid_volume > 0.74 * region) {
    std::ostringstream m;
    m << "insert '" << spec.material << "': solid_volume " << spec.solid_volume << " m^3 is more than the region of "
      << region << " m^3 can hold (0.74 of it, the densest packing of spheres)";
    throw InputError(m.str());
  }
}

InsertReport insert_particles(Simulation& sim, const InsertSpec& spec) {
  spec.sizes.validate("insert '" + spec.material + "'");
  const int mat = sim.material_index(spec.material).index;
  World& w = sim.mutable_world();
  auto& rng = w.rng;
  const auto& reg = spec.region;
  if (!(reg.volume() > 0.0)) throw InputError("insert '" + spec.material + "': the region has no volume");

  check_solid_volume_fits(spec);
  // The spheres it may take, and the memory they need, before any is drawn (issue 30 item 17:
  // `scale = 1e-3` asked for ~1e13 grains and grew until the kernel killed it). At most the
  // solid volume over the smallest sphere's; about 4 KiB per particle once simulated (its state,
  // contacts and neighbour lists: `demcal bench --particles 20000` peaks at 107 MB resident).
  {
    const double ds = spec.sizes.smallest();
    const double n = spec.count > 0 ? static_cast<double>(spec.count) : spec.solid_volume / (M_PI / 6.0 * ds * ds * ds);
    constexpr double kBytesPerParticle = 4096;
    std::ostringstream how;
    how << "up to " << n << " spheres (solid " << spec.solid_volume << " m^3, smallest diameter " << ds
        << " m) x about 4 KiB each";
    require_memory(n * kBytesPerParticle, "insert '" + spec.material + "'", how.str());
  }
  // Draw the sizes.
  std::vector<double> diam;
  double solid = 0.0;
  if (spec.count > 0) {
    for (long long k = 0; k < spec.count; ++k) diam.push_back(spec.sizes.sample(rng));
  } else {
    if (!(spec.solid_volume > 0.0))
      throw InputError("insert '" + spec.material + "': give count > 0 or solid_volume > 0");
    while (solid < spec.solid_volume) {
      const double d = spec.sizes.sample(rng);
      diam.push_back(d);
      solid += M_PI / 6.0 * d * d * d;
    }
  }
  std::sort(diam.begin(), diam.end(), std::greater<>());

  const double dmax = spec.sizes.largest();
  Grid grid{dmax, {}};
  std::vector<Vec3> px;
  std::vector<double> pr;
  auto add_to_grid = [&](const Vec3& x, double r) {
    int a, b, c;
    grid.cell_of(x, a, b, c);
    grid.bins[grid.key(a, b, c)].push_back(static_cast<int>(px.size()));
    px.push_back(x);
    pr.push_back(r);
  };
  for (std::size_t i = 0; i < w.particles.size(); ++i) add_to_grid(w.particles.x[i], w.particles.radius[i]);
  auto free_at = [&](const Vec3& x, double r) {
    int a, b, c;
    grid.cell_of(x, a, b, c);
    const int reach = 1 + static_cast<int>(std::ceil(r / grid.cell));
    for (int i = -reach; i <= reach; ++i)
      for (int j = -reach; j <= reach; ++j)
        for (int k = -reach; k <= reach; ++k) {
          auto it = grid.bins.find(grid.key(a + i, b + j, c + k));
          if (it == grid.bins.end()) continue;
          for (int q : it->second) {
            const double s = r + pr[q];
            if (norm2(x - px[q]) < s * s) return false;
          }
        }
    return true;
  };

  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ParticleSpec> specs;
  InsertReport rep;
  rep.requested = static_cast<long long>(diam.size());
  for (double d : diam) {
    const double r = 0.5 * d;
    bool placed = false;
    for (int attempt = 0; attempt < spec.attempts && !placed; ++attempt) {
      Vec3 x;
      if (reg.shape == RegionShape::Box) {
        if (reg.hi.x - reg.lo.x < d || reg.hi.y - reg.lo.y < d || reg.hi.z - reg.lo.z < d) break;
        x = {reg.lo.x + r + (reg.hi.x - reg.lo.x - d) * u(rng), reg.lo.y + r + (reg.hi.y - reg.lo.y - d) * u(rng),
             reg.lo.z + r + (reg.hi.z - reg.lo.z - d) * u(rng)};
      } else {
        const double rr = reg.radius - r;
        if (rr <= 0.0 || reg.hi.z - reg.lo.z < d) break;
        const double rho = rr * std::sqrt(u(rng)), phi = 2.0 * M_PI * u(rng);
        x = {reg.center.x + rho * std::cos(phi), reg.center.y + rho * std::sin(phi),
             reg.lo.z + r + (reg.hi.z - reg.lo.z - d) * u(rng)};
      }
      if (free_at(x, r)) {
        add_to_grid(x, r);
        specs.push_back({x, r, mat, spec.velocity, {}});
        rep.solid_volume += M_PI / 6.0 * d * d * d;
        placed = true;
      }
    }
    if (!placed) {
      std::ostringstream s;
      s << "insert '" << spec.material << "': placed only " << specs.size() << " of " << diam.size()
        << " spheres (solid fraction reached " << rep.solid_volume / reg.volume() << " of the region) after "
        << spec.attempts
        << " attempts for the next one; enlarge the region, lower the count or solid_volume, or insert in stages";
      throw InputError(s.str());
    }
  }
  sim.add_particles(specs);
  rep.placed = static_cast<long long>(specs.size());
  return rep;
}

}  // namespace demcal
