// SPDX-License-Identifier: GPL-3.0-or-later
// The Verlet list equals a brute-force search (with and without periodic axes), and contact
// history follows the pairs through permutations of the slots.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "neighbor/neighbor_list.hpp"

using namespace demcal;

namespace {

std::set<std::pair<int, int>> brute(const std::vector<Vec3>& x, const std::vector<double>& r, double skin,
                                    const Domain& d) {
  std::set<std::pair<int, int>> out;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      Vec3 dd = x[i] - x[j];
      for (int a = 0; a < 3; ++a)
        if (d.periodic[a]) dd[a] -= d.length(a) * std::nearbyint(dd[a] / d.length(a));
      const double c = r[i] + r[j] + skin;
      if (norm2(dd) < c * c) out.insert({int(i), int(j)});
    }
  return out;
}

}  // namespace

TEST(NeighbourList, MatchesBruteForceIncludingPeriodicAxes) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (bool periodic : {false, true}) {
    Domain d;
    d.lo = {0, 0, 0};
    d.hi = {0.03, 0.0075, 0.02};
    d.periodic = {periodic, periodic, false};  // y has only 2 cells: exercises de-duplication
    std::vector<Vec3> x;
    std::vector<double> r;
    for (int i = 0; i < 800; ++i) {
      // Some outside the box on the periodic axes (positions are never wrapped).
      x.push_back({(periodic ? 1.4 * u(rng) - 0.2 : u(rng)) * 0.03, u(rng) * 0.0075, u(rng) * 0.02});
      r.push_back(0.9e-3 + 0.6e-3 * u(rng));
    }
    const double skin = 0.4e-3;
    CellGrid grid;
    grid.build(x, d, 2 * 1.5e-3 + skin);
    PairList L;
    build_pair_list(x, r, skin, d, grid, L);
    std::set<std::pair<int, int>> got;
    for (int i = 0; i < 800; ++i)
      for (int k = L.offset[i]; k < L.offset[i + 1]; ++k) {
        EXPECT_GT(L.partner[k], i);
        got.insert({i, L.partner[k]});
        if (periodic) {
          Vec3 dd = x[i] - x[L.partner[k]] + L.shift[k];
          EXPECT_LT(norm(dd), r[i] + r[L.partner[k]] + skin);
        }
      }
    EXPECT_EQ(got.size(), L.pairs());  // no duplicates
    EXPECT_EQ(got, brute(x, r, skin, d)) << "periodic " << periodic;
  }
}

// A domain of 2,000 km a side (issue 30 item 21) ended in a bare "out of memory": its 1e9 cells a side
// overflowed the count of cells, which then passed the cap. It gets coarser cells, and the pairs.
TEST(NeighbourList, AHugeDomainGetsCoarserCellsNotAnOverflow) {
  Domain d;
  d.lo = {-1e6, -1e6, -1e6}, d.hi = {1e6, 1e6, 1e6};
  const std::vector<Vec3> x = {{0, 0, 0}, {0.0019, 0, 0}, {0.01, 0, 0}};
  const std::vector<double> r(3, 1e-3);
  CellGrid grid;
  grid.build(x, d, 2e-3 + 4e-4);
  EXPECT_GT(grid.cells(), 0);
  EXPECT_LE(grid.cells(), 8'000'000);
  PairList L;
  build_pair_list(x, r, 4e-4, d, grid, L);
  EXPECT_EQ(L.pairs(), brute(x, r, 4e-4, d).size());
  EXPECT_EQ(L.pairs(), 1u);
}

TEST(NeighbourList, HistoryFollowsPairsThroughAPermutation) {
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {0.01, 0.01, 0.01};
  std::vector<Vec3> x = {{0.002, 0.005, 0.005}, {0.004, 0.005, 0.005}, {0.006, 0.005, 0.005}};
  std::vector<double> r = {1.1e-3, 1.1e-3, 1.1e-3};
  CellGrid grid;
  grid.build(x, d, 3e-3);
  PairList old;
  build_pair_list(x, r, 1e-4, d, grid, old);
  ASSERT_EQ(old.pairs(), 2u);               // (0,1) and (1,2)
  old.history[0] = {{1, 2, 3}, {4, 5, 6}};  // pair (0,1)
  old.history[1] = {{7, 8, 9}, {1, 1, 1}};  // pair (1,2)
  old.touching = {1, 1};
  // New order: old slot 2 first, then 0, then 1. Pair (old 1, old 2) is now (new 2, new 0),
  // stored as (0, 2): orientation flips, so the history is negated.
  const std::vector<int> old_of_new = {2, 0, 1};
  std::vector<Vec3> xn = {x[2], x[0], x[1]};
  grid.build(xn, d, 3e-3);
  PairList fresh;
  build_pair_list(xn, r, 1e-4, d, grid, fresh);
  carry_history(old, old_of_new, fresh);
  for (int i = 0; i < 3; ++i)
    for (int k = fresh.offset[i]; k < fresh.offset[i + 1]; ++k) {
      const int j = fresh.partner[k];
      if (i == 1 && j == 2) {
        EXPECT_EQ(fresh.history[k].spring.x, 1);  // old (0,1), same orientation
      }
      if (i == 0 && j == 2) {
        EXPECT_EQ(fresh.history[k].spring.x, -7);  // old (1,2), flipped
        EXPECT_EQ(fresh.history[k].rolling_torque.z, -1);
      }
      EXPECT_EQ(fresh.touching[k], 1);
    }
  // History of a pair that was not touching is not carried (it is stale).
  old.touching = {1, 0};
  PairList again;
  build_pair_list(xn, r, 1e-4, d, grid, again);
  carry_history(old, old_of_new, again);
  for (int k = again.offset[0]; k < again.offset[1]; ++k)
    if (again.partner[k] == 2) {
      EXPECT_EQ(again.touching[k], 0);
      EXPECT_EQ(again.history[k].spring.x, 0);
    }
}
