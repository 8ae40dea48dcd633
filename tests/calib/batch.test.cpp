// SPDX-License-Identifier: GPL-3.0-or-later
// Batches of evaluations on the threads of one process: every point evaluated once, results carry
// their index and point, a throwing evaluation becomes a failed result with its message, and the
// MPI message form of an evaluation round-trips exactly. (The MPI run itself: tests/app/mpi_sweep.)
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <thread>

#include "calib/batch.hpp"

using namespace demcal::calib;

TEST(Batch, EveryPointOnceOnFourSlotsAndFailuresAreKept) {
  std::vector<BatchPoint> pts;
  for (std::size_t i = 0; i < 23; ++i) pts.push_back({i, {0.1 * static_cast<double>(i), 2.0}});
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (i != 4) todo.push_back(i);  // point 4 "already in the log"
  std::atomic<int> running{0}, most{0};
  const PointEvaluator f = [&](const BatchPoint& p) {
    const int now = ++running;
    int m = most.load();
    while (now > m && !most.compare_exchange_weak(m, now)) {}
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    --running;
    if (p.index == 7) throw std::runtime_error("seed 1: particles left the domain");
    Evaluation e;
    e.values = {p.x[0] * p.x[1]};
    e.seeds = {1};
    return e;
  };
  std::map<std::size_t, Evaluation> got;
  BatchSettings s;
  s.slots = 4;
  run_batch(pts, todo, f, s, [&](const BatchResult& r) {
    EXPECT_EQ(got.count(r.index), 0u);
    got[r.index] = r.evaluation;
  });
  EXPECT_EQ(got.size(), 22u);
  EXPECT_EQ(got.count(4), 0u);
  EXPECT_LE(most.load(), 4);
  EXPECT_GE(most.load(), 2);
  for (const auto& [i, e] : got) {
    EXPECT_EQ(e.index, static_cast<std::int64_t>(i));
    EXPECT_EQ(e.x, pts[i].x);
    if (i == 7) {
      EXPECT_TRUE(e.failed);
      EXPECT_EQ(e.message, "seed 1: particles left the domain");
    } else {
      EXPECT_FALSE(e.failed);
      EXPECT_DOUBLE_EQ(e.values.at(0), pts[i].x[0] * 2.0);
    }
  }
}

TEST(Batch, EvaluationMessageRoundTripsBitForBit) {
  Evaluation e;
  e.x = {0.1, 1.0 / 3.0, -2e300};
  e.seeds = {1, 18446744073709551615ull};
  e.values = {29.123456789012345, NAN};
  e.objective = 1e-300;
  e.failed = true;
  e.message = std::string("seed 2: \0 odd", 13);
  e.wall_seconds = 12.5;
  e.index = 41;
  const Evaluation b = unpack_evaluation(pack_evaluation(e));
  EXPECT_EQ(b.x, e.x);
  EXPECT_EQ(b.seeds, e.seeds);
  EXPECT_EQ(b.values[0], e.values[0]);
  EXPECT_TRUE(std::isnan(b.values[1]));
  EXPECT_EQ(b.objective, e.objective);
  EXPECT_TRUE(b.failed);
  EXPECT_EQ(b.message, e.message);
  EXPECT_EQ(b.wall_seconds, e.wall_seconds);
  EXPECT_EQ(b.index, 41);
  EXPECT_THROW(unpack_evaluation(pack_evaluation(e).substr(0, 20)), std::runtime_error);
}

TEST(Batch, DefaultSlotsShareTheCoresAmongThreads) {
  BatchSettings s;
  s.threads_per_evaluation = 1;
  const int one = batch_slots(s);
  EXPECT_EQ(one, cores_of_this_process());
  s.threads_per_evaluation = 1000;
  EXPECT_EQ(batch_slots(s), 1);
  s.slots = 3;
  EXPECT_EQ(batch_slots(s), 3);
}
