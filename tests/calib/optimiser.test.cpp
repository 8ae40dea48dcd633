// SPDX-License-Identifier: GPL-3.0-or-later
// The calibration loop on cheap analytic stand-in objectives: recovers a known minimum, resumes
// after an interruption without repeating evaluations, handles failing evaluations, and refuses
// bad settings and mismatched logs.
#include <gtest/gtest.h>

#include "core/hash.hpp"

#include <cmath>
#include <filesystem>

#include "calib/optimiser.hpp"
#include "core/error.hpp"
#include "io/evaluation_log.hpp"

using namespace demcal;
using namespace demcal::calib;

namespace {

// A smooth bowl with its minimum at (0.3, 0.55): a stand-in for (AoR - target)^2.
Evaluation bowl(const std::vector<double>& x) {
  Evaluation e;
  const double v = 10 * (x[0] - 0.3) * (x[0] - 0.3) + 4 * (x[1] - 0.55) * (x[1] - 0.55);
  e.values = {v};
  e.seeds = {1};
  e.objective = v;
  return e;
}

const std::vector<Parameter> kParams = {{"mu_s", 0.1, 0.9, 0.5}, {"mu_r", 0.0, 1.0, 0.2}};

}  // namespace

TEST(Calibrate, RecoversTheMinimumOfAnAnalyticObjective) {
  for (const char* algorithm : {"bobyqa", "neldermead", "sbplx", "cobyla", "directl+bobyqa"}) {
    MemoryStore store;
    OptimiserSettings st;
    st.algorithm = algorithm;
    st.xtol_abs = 1e-5;
    st.max_evaluations = 400;
    const CalibrationResult r = calibrate(kParams, st, bowl, store);
    EXPECT_NEAR(r.best_x[0], 0.3, 2e-3) << algorithm;
    EXPECT_NEAR(r.best_x[1], 0.55, 2e-3) << algorithm;
    EXPECT_EQ(static_cast<std::size_t>(r.evaluations), store.evaluations().size());
  }
}

TEST(Calibrate, ResumesAfterAnInterruptionWithoutRepeatingEvaluations) {
  const auto path = (std::filesystem::temp_directory_path() / "demcal_calib_resume.h5").string();
  std::filesystem::remove(path);
  OptimiserSettings st;
  st.xtol_abs = 1e-6;
  st.max_evaluations = 60;
  // Uninterrupted reference.
  MemoryStore ref_store;
  const CalibrationResult ref = calibrate(kParams, st, bowl, ref_store);
  // Interrupted after 12 evaluations (the 13th call "crashes" the process: stop_on_failure).
  int calls = 0;
  auto crashing = [&](const std::vector<double>& x) {
    if (++calls > 12) throw std::runtime_error("killed");
    return bowl(x);
  };
  {
    io::Hdf5EvaluationLog log(path, {"mu_s", "mu_r"}, "config", false);
    EXPECT_THROW(calibrate(kParams, st, crashing, log), std::runtime_error);
  }
  int fresh = 0;
  auto counting = [&](const std::vector<double>& x) {
    ++fresh;
    return bowl(x);
  };
  io::Hdf5EvaluationLog log(path, {"mu_s", "mu_r"}, "config", true);
  EXPECT_EQ(log.evaluations().size(), 12u);
  const CalibrationResult r = calibrate(kParams, st, counting, log);
  EXPECT_EQ(r.replayed, 12);
  EXPECT_EQ(fresh, ref.evaluations - 12);
  EXPECT_EQ(r.best_x, ref.best_x);  // the same search, bit for bit
  // A log made for other parameters or another config is refused.
  EXPECT_THROW(io::Hdf5EvaluationLog(path, {"mu_s"}, "config", true), InputError);
  EXPECT_THROW(io::Hdf5EvaluationLog(path, {"mu_s", "mu_r"}, "other", true), InputError);
  EXPECT_THROW(io::Hdf5EvaluationLog(path, {"mu_s", "mu_r"}, "config", false), InputError);
  std::filesystem::remove(path);
}

TEST(Calibrate, FailingEvaluationsArePenalisedAndLoggedOrStopClearly) {
  // Simulations "explode" for mu_s > 0.7: penalised, logged with the message, search still converges.
  auto fragile = [](const std::vector<double>& x) {
    if (x[0] > 0.7) throw SimulationError("unstable at step 12: overlap too large", 12);
    return bowl(x);
  };
  MemoryStore store;
  OptimiserSettings st;
  st.algorithm = "directl+bobyqa";
  st.max_evaluations = 300;
  st.xtol_abs = 1e-5;
  const CalibrationResult r = calibrate(kParams, st, fragile, store);
  EXPECT_GT(r.failed, 0);
  EXPECT_NEAR(r.best_x[0], 0.3, 5e-3);
  bool logged = false;
  for (const auto& e : store.evaluations())
    if (e.failed) logged = logged || (e.message.find("unstable at step 12") != std::string::npos && e.x[0] > 0.7);
  EXPECT_TRUE(logged);
  // stop_on_failure: stops at the first failure with the message.
  MemoryStore store2;
  st.stop_on_failure = true;
  const CalibrationResult r2 = calibrate(kParams, st, fragile, store2);
  EXPECT_NE(r2.stop_reason.find("failed and stop_on_failure is set: unstable at step 12"), std::string::npos)
      << r2.stop_reason;
}

TEST(Calibrate, BadSettingsAreNamed) {
  MemoryStore store;
  OptimiserSettings st;
  st.algorithm = "genetic";
  try {
    calibrate(kParams, st, bowl, store);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown optimisation algorithm 'genetic' (known: bobyqa"), std::string::npos);
  }
  EXPECT_THROW(calibrate({{"mu_s", 0.5, 0.2, 0.3}}, {}, bowl, store), InputError);
  EXPECT_THROW(calibrate({{"mu_s", 0.1, 0.9, 0.5}, {"mu_s", 0.1, 0.9, 0.5}}, {}, bowl, store), InputError);
}

TEST(Calibrate, StopWhenEndsTheSearchWithItsReason) {
  // A 1-D stand-in for "AoR within tolerance of the target": stop once |x - 0.3| < 0.05.
  MemoryStore store;
  OptimiserSettings st;
  st.algorithm = "cobyla";
  st.max_evaluations = 100;
  st.xtol_abs = 1e-9;
  st.stop_when = [](const Evaluation& e) { return std::fabs(e.x[0] - 0.3) < 0.05 ? std::string("close enough") : ""; };
  const std::vector<Parameter> one = {{"mu_r", 0.0, 1.0, 0.9}};
  auto f = [](const std::vector<double>& x) {
    Evaluation e;
    e.objective = (x[0] - 0.3) * (x[0] - 0.3);
    e.values = {e.objective};
    return e;
  };
  const CalibrationResult r = calibrate(one, st, f, store);
  EXPECT_EQ(r.stop_reason, "close enough");
  EXPECT_LT(std::fabs(store.evaluations().back().x[0] - 0.3), 0.05);
  for (std::size_t k = 0; k + 1 < store.evaluations().size(); ++k)  // it stopped at the first such point
    EXPECT_GE(std::fabs(store.evaluations()[k].x[0] - 0.3), 0.05);
}

TEST(Calibrate, BobyqaEvaluatesAStartNearABoundWhereItIsGiven) {
  // Without the cut step BOBYQA would first evaluate mu_r at 0.05 (bound + step), not at 0.03.
  const std::vector<Parameter> params = {{"mu_r", 0.0, 0.8, 0.03}};
  OptimiserSettings st;
  st.initial_step = 0.05;
  st.max_evaluations = 5;
  MemoryStore store;
  std::vector<double> tried;
  calibrate(
      params, st,
      [&](const std::vector<double>& x) {
        tried.push_back(x[0]);
        Evaluation e;
        e.values = {(x[0] - 0.2) * (x[0] - 0.2)};
        e.seeds = {1};
        e.objective = e.values[0];
        return e;
      },
      store);
  ASSERT_FALSE(tried.empty());
  EXPECT_DOUBLE_EQ(tried.front(), 0.03);
  for (double x : tried) EXPECT_GE(x, 0.0);
}

namespace {

// e(x) = 0.56 + 0.7 x - 0.4 x^2 plus a fixed "realisation noise" of +-0.004: a stand-in for the
// void ratio against the preparation friction (monotone on [0, 0.8], noisy).
Evaluation void_ratio_like(const std::vector<double>& x) {
  Evaluation e;
  const double noise = 0.004 * std::sin(1e3 * x[0]);
  e.values = {0.56 + 0.7 * x[0] - 0.4 * x[0] * x[0] + noise};
  e.seeds = {1};
  e.objective = 0;
  return e;
}

}  // namespace

TEST(Calibrate, SecantFindsTheRootOfANoisyMonotoneResponseInFewEvaluations) {
  for (double target : {0.60, 0.70, 0.80, 0.85}) {
    OptimiserSettings st;
    st.algorithm = "secant";
    st.initial_step = 0.1;
    st.max_evaluations = 8;
    st.residual = [&](const Evaluation& e) { return e.values[0] - target; };
    st.stop_when = [&](const Evaluation& e) {
      return std::fabs(e.values[0] - target) <= 0.005 ? std::string("within tolerance") : std::string();
    };
    MemoryStore store;
    const CalibrationResult r = calibrate({{"prep_friction", 0.0, 0.8, 0.45}}, st, void_ratio_like, store);
    EXPECT_EQ(r.stop_reason, "within tolerance") << target;
    EXPECT_LE(r.evaluations, 5) << target;
    for (const auto& e : store.evaluations()) EXPECT_TRUE(e.x[0] >= 0.0 && e.x[0] <= 0.8);
    std::printf("secant: target %.2f reached in %d evaluations\n", target, r.evaluations);
  }
}

// The packing fit of the CI's small sinkhole box: from prep_friction = 0.1 upwards to e = 0.80
// +- 0.01. Its void ratio, measured at nine frictions, is e = 0.565 + 0.79 x - 0.358 x^2 with
// realisation noise of standard deviation 0.005 (0.3174 -> 0.789, 0.3344 -> 0.783, 0.3275 ->
// 0.787): here white noise, uniform in +-0.009, from a hash of x and of the realisation. A secant
// through the last two points took the noise for the slope and wandered below the root for its
// whole budget; the step from the line through every point keeps the trend.
TEST(Calibrate, SecantKeepsTheTrendWhenNoiseTiltsTheLastTwoPoints) {
  int reached = 0, worst = 0;
  constexpr int kRealisations = 40;
  for (int k = 0; k < kRealisations; ++k) {
    const auto e_of = [k](const std::vector<double>& x) {
      const std::uint64_t h = demcal::fnv1a(reinterpret_cast<const char*>(&x[0]), sizeof(double),
                                            0xcbf29ce484222325ULL + static_cast<std::uint64_t>(k));
      const double u = static_cast<double>(h >> 11) * 0x1.0p-53;  // [0, 1)
      Evaluation e;
      e.values = {0.565 + 0.79 * x[0] - 0.358 * x[0] * x[0] + 0.009 * (2 * u - 1)};
      e.seeds = {1};
      return e;
    };
    OptimiserSettings st;
    st.algorithm = "secant";
    st.initial_step = 0.1;
    st.max_evaluations = 8;
    st.residual = [](const Evaluation& e) { return e.values[0] - 0.80; };
    st.stop_when = [](const Evaluation& e) {
      return std::fabs(e.values[0] - 0.80) <= 0.01 ? std::string("within tolerance") : std::string();
    };
    MemoryStore store;
    const CalibrationResult r = calibrate({{"prep_friction", 0.0, 0.8, 0.1}}, st, e_of, store);
    if (r.stop_reason == "within tolerance") ++reached, worst = std::max(worst, r.evaluations);
  }
  std::printf(
      "secant from 0.1 to e = 0.80 +- 0.01 under noise of sd 0.005: %d of %d realisations reached, in at most "
      "%d evaluations\n",
      reached, kRealisations, worst);
  EXPECT_EQ(reached, kRealisations);
  EXPECT_LE(worst, 5);  // the two-point secant needed up to 7 of the 8 (and the real box all 8, in vain)
}

TEST(Calibrate, SecantSaysWhenTheTargetLiesOutsideTheRangeAndRefusesSeveralParameters) {
  OptimiserSettings st;
  st.algorithm = "secant";
  st.initial_step = 0.1;
  st.max_evaluations = 20;
  st.residual = [](const Evaluation& e) { return e.values[0] - 2.0; };  // e(x) < 1 everywhere
  MemoryStore store;
  const CalibrationResult r = calibrate({{"prep_friction", 0.0, 0.8, 0.45}}, st, void_ratio_like, store);
  EXPECT_NE(r.stop_reason.find("the target lies outside the range"), std::string::npos) << r.stop_reason;
  EXPECT_LT(r.evaluations, 20);
  EXPECT_NEAR(store.evaluations().back().x[0], 0.8, 1e-12);  // it went up to the bound nearest the target
  MemoryStore s2;
  EXPECT_THROW(calibrate(kParams, st, bowl, s2), InputError);
  OptimiserSettings no_residual;
  no_residual.algorithm = "secant";
  EXPECT_THROW(calibrate({{"x", 0.0, 1.0, 0.5}}, no_residual, bowl, s2), InputError);
}
