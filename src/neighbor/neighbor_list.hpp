// SPDX-License-Identifier: GPL-3.0-or-later
// Neighbour search: a uniform cell grid (cell edge >= 2 R_max + skin) and a half Verlet list in
// compressed-row form. Pair (i, j) is stored once, under i, with j > i, so orientation is canonical
// and the list is a deterministic function of the positions it was built from. The contact history
// lives beside the list (one entry per stored pair) and is carried across rebuilds, also across
// permutations of the particle slots (spatial sorting, removal).
#pragma once
#include <cstdint>
#include <vector>

#include "contact/contact_law.hpp"
#include "core/domain.hpp"
#include "core/vec3.hpp"

namespace demcal {

struct PairList {
  std::vector<int> offset;              // size n + 1; pairs of i are [offset[i], offset[i+1])
  std::vector<int> partner;             // j > i
  std::vector<ContactHistory> history;  // per stored pair; meaningful only where touching = 1
  std::vector<std::uint8_t> touching;   // 1 if the pair overlapped at the last force pass
  std::vector<Vec3> shift;              // periodic image shift added to x_i - x_j (empty if no periodic axis)
  std::vector<int> row;                 // the i of each pair (derived from offset by index_rows)

  // row from offset: whoever sets offset (the list's build, a checkpoint's reading) calls it.
  void index_rows() {
    row.resize(partner.size());
    for (int i = 0; i + 1 < static_cast<int>(offset.size()); ++i)
      for (int k = offset[i]; k < offset[i + 1]; ++k) row[k] = i;
  }

  std::size_t pairs() const { return partner.size(); }
  void clear() {
    offset.assign(1, 0);
    partner.clear();
    history.clear();
    touching.clear();
    shift.clear();
    row.clear();
  }
};

class CellGrid {
 public:
  // Bins the points; `cutoff` is the largest interaction distance (2 R_max + skin).
  void build(const std::vector<Vec3>& x, const Domain& domain, double cutoff);
  int cell_of_point(const Vec3& p) const;
  const std::vector<int>& cell_of() const { return cell_of_; }
  // Particles of a cell are cell_particles()[cell_start()[c] .. cell_start()[c+1]).
  const std::vector<int>& cell_start() const { return cell_start_; }
  const std::vector<int>& cell_particles() const { return cell_particles_; }
  // The distinct neighbour cells of cell c, c included (wrapping periodic axes).
  int neighbour_cells(int c, int out[27]) const;
  int cells() const { return n_[0] * n_[1] * n_[2]; }

 private:
  int n_[3] = {1, 1, 1};
  double inv_size_[3] = {0, 0, 0};
  Domain domain_;
  std::vector<int> cell_of_, cell_start_, cell_particles_;
};

// Builds the half list of all pairs with |x_i - x_j| < R_i + R_j + skin (minimum image on periodic
// axes). `grid` must have been built from the same x.
void build_pair_list(const std::vector<Vec3>& x, const std::vector<double>& radius, double skin, const Domain& domain,
                     const CellGrid& grid, PairList& out);

// Copies each pair's history from `old` (in the slot numbering before the permutation) to `fresh`.
// old_of_new[i] is the old slot of new slot i. A pair stored the other way round in `old` gets its
// history negated (n, v_tr and omega_rel all change sign with the orientation).
void carry_history(const PairList& old, const std::vector<int>& old_of_new, PairList& fresh);

}  // namespace demcal
