// SPDX-License-Identifier: GPL-3.0-or-later
#include "neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace demcal {

void CellGrid::build(const std::vector<Vec3>& x, const Domain& domain, double cutoff) {
  domain_ = domain;
  const long long cap = 8'000'000;  // cells; a sparse domain falls back to coarser cells
  double edge = cutoff;
  for (;;) {  // the count in double: 1e9 cells a side (a 2,000 km domain) overflowed a long long
    double total = 1;
    for (int a = 0; a < 3; ++a) total *= std::max(1.0, std::floor(domain.length(a) / edge));
    if (total <= static_cast<double>(cap)) break;
    edge *= 1.5;
  }
  for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::floor(domain.length(a) / edge)));
  for (int a = 0; a < 3; ++a) inv_size_[a] = n_[a] / domain.length(a);
  const int nc = cells();
  const int np = static_cast<int>(x.size());
  cell_of_.resize(np);
  cell_start_.assign(nc + 1, 0);
  for (int i = 0; i < np; ++i) {
    cell_of_[i] = cell_of_point(x[i]);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (int c = 0; c < nc; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(np);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < np; ++i) cell_particles_[fill[cell_of_[i]]++] = i;
}

int CellGrid::cell_of_point(const Vec3& p) const {
  int idx[3];
  for (int a = 0; a < 3; ++a) {
    double u = p[a] - domain_.lo[a];
    if (domain_.periodic[a]) {
      const double len = domain_.length(a);
      u -= len * std::floor(u / len);
    }
    int k = static_cast<int>(std::floor(u * inv_size_[a]));
    idx[a] = std::clamp(k, 0, n_[a] - 1);  // monotone clamp keeps near neighbours adjacent
  }
  return (idx[2] * n_[1] + idx[1]) * n_[0] + idx[0];
}

int CellGrid::neighbour_cells(int c, int out[27]) const {
  const int cx = c % n_[0], cy = (c / n_[0]) % n_[1], cz = c / (n_[0] * n_[1]);
  int count = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    int z = cz + dz;
    if (z < 0 || z >= n_[2]) {
      if (!domain_.periodic[2]) continue;
      z = (z + n_[2]) % n_[2];
    }
    for (int dy = -1; dy <= 1; ++dy) {
      int y = cy + dy;
      if (y < 0 || y >= n_[1]) {
        if (!domain_.periodic[1]) continue;
        y = (y + n_[1]) % n_[1];
      }
      for (int dx = -1; dx <= 1; ++dx) {
        int xx = cx + dx;
        if (xx < 0 || xx >= n_[0]) {
          if (!domain_.periodic[0]) continue;
          xx = (xx + n_[0]) % n_[0];
        }
        const int id = (z * n_[1] + y) * n_[0] + xx;
        if (std::find(out, out + count, id) == out + count) out[count++] = id;  // few cells on an axis
      }
    }
  }
  return count;
}

namespace {

inline Vec3 minimum_image(Vec3 d, const Domain& domain) {
  for (int a = 0; a < 3; ++a)
    if (domain.periodic[a]) {
      const double len = domain.length(a);
      d[a] -= len * std::nearbyint(d[a] / len);
    }
  return d;
}

}  // namespace

void build_pair_list(const std::vector<Vec3>& x, const std::vector<double>& radius, double skin, const Domain& domain,
                     const CellGrid& grid, PairList& out) {
  const int np = static_cast<int>(x.size());
  const bool periodic = domain.any_periodic();
  const auto& start = grid.cell_start();
  const auto& members = grid.cell_particles();
  const auto& cell_of = grid.cell_of();
  out.offset.assign(np + 1, 0);

  // Two passes (count, then fill) so that the list is built in parallel yet in a fixed order.
  auto visit = [&](int i, auto&& emit) {
    int cells[27];
    const int nc = grid.neighbour_cells(cell_of[i], cells);
    std::sort(cells, cells + nc);
    for (int q = 0; q < nc; ++q) {
      const int c = cells[q];
      for (int s = start[c]; s < start[c + 1]; ++s) {
        const int j = members[s];
        if (j <= i) continue;
        Vec3 d = x[i] - x[j];
        if (periodic) d = minimum_image(d, domain);
        const double cut = radius[i] + radius[j] + skin;
        if (norm2(d) < cut * cut) emit(j, d);
      }
    }
  };
#pragma omp parallel for schedule(static)
  for (int i = 0; i < np; ++i) {
    int count = 0;
    visit(i, [&](int, const Vec3&) { ++count; });
    out.offset[i + 1] = count;
  }
  for (int i = 0; i < np; ++i) out.offset[i + 1] += out.offset[i];
  const std::size_t total = out.offset[np];
  out.partner.resize(total);
  out.history.assign(total, ContactHistory{});
  out.touching.assign(total, 0);
  out.shift.assign(periodic ? total : 0, Vec3{});
#pragma omp parallel for schedule(static)
  for (int i = 0; i < np; ++i) {
    int k = out.offset[i];
    visit(i, [&](int j, const Vec3& d) {
      out.partner[k] = j;
      if (periodic) out.shift[k] = d - (x[i] - x[j]);
      ++k;
    });
    // Sort each row by partner so that the row order does not depend on the cell layout.
    const int b = out.offset[i], e = out.offset[i + 1];
    if (!periodic) {
      std::sort(out.partner.begin() + b, out.partner.begin() + e);
    } else {
      std::vector<std::pair<int, Vec3>> row;
      for (int q = b; q < e; ++q) row.emplace_back(out.partner[q], out.shift[q]);
      std::sort(row.begin(), row.end(), [](auto& l, auto& r) { return l.first < r.first; });
      for (int q = b; q < e; ++q) {
        out.partner[q] = row[q - b].first;
        out.shift[q] = row[q - b].second;
      }
    }
  }
  out.index_rows();
}

void carry_history(const PairList& old, const std::vector<int>& old_of_new, PairList& fresh) {
  if (old.partner.empty()) return;
  const int np = static_cast<int>(fresh.offset.size()) - 1;
  const int old_rows = static_cast<int>(old.offset.size()) - 1;  // slots beyond this are new particles
  auto find = [&](int a, int b) -> const ContactHistory* {
    if (a >= old_rows || b >= old_rows) return nullptr;
    for (int k = old.offset[a]; k < old.offset[a + 1]; ++k)
      if (old.partner[k] == b) return old.touching[k] ? &old.history[k] : nullptr;
    return nullptr;
  };
#pragma omp parallel for schedule(static)
  for (int i = 0; i < np; ++i) {
    const int oi = old_of_new[i];
    for (int k = fresh.offset[i]; k < fresh.offset[i + 1]; ++k) {
      const int oj = old_of_new[fresh.partner[k]];
      if (oi < oj) {
        if (const ContactHistory* h = find(oi, oj)) {
          fresh.history[k] = *h;
          fresh.touching[k] = 1;
        }
      } else if (const ContactHistory* h = find(oj, oi)) {
        fresh.history[k] = {-h->spring, -h->rolling_torque};
        fresh.touching[k] = 1;
      }
    }
  }
}

}  // namespace demcal
