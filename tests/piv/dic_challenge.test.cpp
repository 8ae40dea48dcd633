// SPDX-License-Identifier: GPL-3.0-or-later
// The acceptance checks of ../shared/data/piv/README.md on the public DIC Challenge images (Reu et
// al. 2018, 2022) and DICe's integer-shift set. Skipped where that folder is absent (a user's own
// clone); the synthetic tests in speckle.test.cpp always run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "piv/correlate.hpp"
#include "piv/sequence.hpp"
#include "core/error.hpp"
#include "support/report.hpp"

using namespace demcal;
using namespace demcal::piv;
namespace fs = std::filesystem;

namespace {

std::string data_dir() {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  return (fs::path(src ? src : ".") / ".." / "shared" / "data" / "piv").string();
}

#define REQUIRE_DATA(sub)                         \
  const std::string dir = data_dir() + "/" + sub; \
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent (the DIC Challenge images)";

struct Stats {
  double mean = 0, sd = 0, min_cc = 1;
  int n = 0, invalid = 0;
};

Stats stats(const PivField& f, bool u, double truth = 0) {
  Stats s;
  double sum = 0, sq = 0;
  for (const auto& p : f.subsets) {
    if (!p.valid()) {
      ++s.invalid;
      continue;
    }
    const double e = (u ? p.u : p.v) - truth;
    sum += e, sq += e * e, ++s.n;
    s.min_cc = std::min(s.min_cc, p.zncc);
  }
  s.mean = sum / s.n;
  s.sd = std::sqrt(std::max(0.0, sq / s.n - s.mean * s.mean));
  return s;
}

// ROI rectangle so that every centre is at least S/2 + 5 px from the border.
Roi inner(const Image& im, int S, double extra = 0) {
  const double m = S / 2 + 5 + extra;
  return {m, m, im.width - 1 - m, im.height - 1 - m, {}, {}};
}

std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || !(std::isdigit(line[0]) || line[0] == '-')) continue;
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::atof(cell.c_str()));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST(DicChallenge, Sample5SubpixelTranslationWithContrastChange) {
  REQUIRE_DATA("dicchallenge1_sample05_translation");
  const Image ref = load_image(dir + "/sample5_reference.tif");
  PivSettings s;
  s.subset = 31;
  s.step = 20;
  s.roi = inner(ref, 31);
  const struct {
    const char* file;
    double truth;
  } cases[] = {{"sample5_000_X0.00_Y0.00_N2_C75_R10.tif", 0.0}, {"sample5_001_X0.10_Y0.10_N2_C100_R20.tif", 0.10}};
  for (const auto& c : cases) {
    const Image def = load_image(dir + "/" + c.file);
    const PivField f = correlate(ref, def, make_grid(ref.width, ref.height, s), s);
    EXPECT_GE(f.subsets.size(), 400u);
    const Stats su = stats(f, true, c.truth), sv = stats(f, false, c.truth);
    EXPECT_EQ(su.invalid, 0) << c.file;
    const double tol_mean = c.truth == 0 ? 0.005 : 0.010;
    EXPECT_LE(std::fabs(su.mean), tol_mean) << c.file;
    EXPECT_LE(std::fabs(sv.mean), tol_mean) << c.file;
    EXPECT_LE(su.sd, 0.010) << c.file;
    EXPECT_LE(sv.sd, 0.010) << c.file;
    EXPECT_GE(su.min_cc, 0.99) << c.file;
    demcal::testing::report(std::string("PIV sample 5 ") + c.file + ": mean u error", su.mean, 0.0, tol_mean);
    demcal::testing::report(std::string("PIV sample 5 ") + c.file + ": std u", su.sd, 0.0, 0.010);
    std::printf("sample 5 %s: %zu points, u err mean %.4f sd %.4f, v err mean %.4f sd %.4f, min ZNCC %.4f\n", c.file,
                f.subsets.size(), su.mean, su.sd, sv.mean, sv.sd, su.min_cc);
  }
}

TEST(DicChallenge, IntegerShiftsFromOneSeedAndChainedIncrements) {
  REQUIRE_DATA("dice_integer_shift");
  const Image ref = load_image(dir + "/ref.tif");
  PivSettings s;
  s.subset = 31;
  s.step = 16;
  s.search_radius = 16;
  Image prev = ref;
  double chained_u = 0, chained_v = 0;
  for (int k : {1, 2, 5, 10, 15}) {
    const Image def = load_image(dir + "/def_" + std::to_string(k) + ".tif");
    s.roi = {15, 15, 511.0 - k - 15, 511.0 - k - 15, {}, {}};  // centres: subsets inside x, y in [0, 511 - k]
    const PivField f = correlate(ref, def, make_grid(ref.width, ref.height, s), s);  // one seed, no guess
    double worst = 0, min_cc = 1;
    int invalid = 0;
    for (const auto& p : f.subsets) {
      if (!p.valid()) ++invalid;
      worst = std::max({worst, std::fabs(p.u - k), std::fabs(p.v - k)});
      min_cc = std::min(min_cc, p.zncc);
    }
    EXPECT_EQ(invalid, 0) << "k = " << k;
    EXPECT_LE(worst, 0.01) << "k = " << k;
    EXPECT_GE(min_cc, 0.999) << "k = " << k;
    std::printf("integer shift %d: %zu points, max |error| %.2e px, min ZNCC %.6f\n", k, f.subsets.size(), worst,
                min_cc);
    if (k == 15) demcal::testing::report("PIV integer shift 15 px from one seed: max |error|", worst, 0.0, 0.01);
    // increment from the previous image, at the centre subset
    PivSettings si = s;
    si.roi = {100, 100, 300, 300, {}, {}};
    const PivField inc = correlate(prev, def, make_grid(ref.width, ref.height, si), si);
    chained_u += stats(inc, true).mean;
    chained_v += stats(inc, false).mean;
    prev = def;
  }
  EXPECT_NEAR(chained_u, 15.0, 0.02);
  EXPECT_NEAR(chained_v, 15.0, 0.02);
  demcal::testing::report("PIV chained increments 1-2-5-10-15 px: sum u", chained_u, 15.0, 0.02 / 15);
}

// Issue 13, item 12: a sequence from one seed carried the seed's guess twice (the integer search
// gives the whole displacement and the guess was added to it), so each frame after the first
// started the seed off by the previous frame's displacement. Tracked from one seed with the
// integer search: ref, 1, 2, 5, 10, 15 px and ref, 10, 10 px (a repeated frame) as the issue
// reported them, and ref, 15, 15 px: on these images IC-GN happens to recover from the 10 px
// error of the first two, but not from the 15 px of the third (best ZNCC 0.49 before the fix).
// Each frame must give the exact shift.
TEST(DicChallenge, IntegerShiftSequencesFromOneSeedTrackEveryFrame) {
  REQUIRE_DATA("dice_integer_shift");
  SequenceSettings s;
  s.piv.subset = 31;
  s.piv.step = 16;
  s.piv.search_radius = 16;
  s.piv.seed = Point2{256, 256};
  s.piv.roi = {15, 15, 511.0 - 15 - 15, 511.0 - 15 - 15, {}, {}};  // subsets inside every frame's overlap
  for (const std::vector<int>& shifts :
       {std::vector<int>{0, 1, 2, 5, 10, 15}, std::vector<int>{0, 10, 10}, std::vector<int>{0, 15, 15}}) {
    auto image = [&](int k) {
      return load_image(dir +
                        (shifts[k] == 0 ? std::string("/ref.tif") : "/def_" + std::to_string(shifts[k]) + ".tif"));
    };
    SequenceResult r;
    ASSERT_NO_THROW(r = track_sequence(static_cast<int>(shifts.size()), image, s))
        << "sequence ending " << shifts.back();
    ASSERT_EQ(r.frames.size(), shifts.size());
    for (std::size_t k = 1; k < shifts.size(); ++k) {
      double worst = 0;
      int invalid = 0;
      for (const auto& p : r.frames[k].points) {
        if (!p.valid()) {
          ++invalid;
          continue;
        }
        worst = std::max({worst, std::fabs(p.u - shifts[k]), std::fabs(p.v - shifts[k])});
      }
      EXPECT_EQ(invalid, 0) << "frame " << k << " (" << shifts[k] << " px)";
      EXPECT_LE(worst, 0.01) << "frame " << k << " (" << shifts[k] << " px)";
    }
  }
}

// Issue 13, item 13: a seed rejected because IC-GN did not converge is reported as such (with the
// iteration count), not as "best ZNCC 0.999 < cc_seed 0.9".
TEST(DicChallenge, SeedRejectionSaysItDidNotConverge) {
  REQUIRE_DATA("dice_integer_shift");
  const Image ref = load_image(dir + "/ref.tif");
  const Image def = load_image(dir + "/def_1.tif");
  PivSettings s;
  s.subset = 31;
  s.step = 16;
  s.seed = Point2{256, 256};
  s.search_radius = 0;   // no integer search: the guess stays 1 px off
  s.max_iterations = 1;  // and one iteration cannot converge from there
  s.convergence = 1e-12;
  try {
    correlate(ref, def, make_grid(ref.width, ref.height, s), s);
    FAIL() << "the seed was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("did not converge within 1 IC-GN iteration"), std::string::npos) << m;
    EXPECT_EQ(m.find("< cc_seed"), std::string::npos) << m;
  }
}

TEST(DicChallenge, Sample14SinusoidColumnMeans) {
  REQUIRE_DATA("dicchallenge1_sample14_sinusoid");
  const Image ref = load_image(dir + "/sample14_reference.tif");
  const auto truth_rows = read_csv(dir + "/ground_truth_u_of_x.csv");
  std::map<int, std::vector<double>> truth;  // x -> u for L1, L3, L5
  for (const auto& r : truth_rows) truth[static_cast<int>(r[0])] = {r[1], r[3], r[5]};
  PivSettings s;
  s.subset = 31;
  s.step = 8;
  s.roi = {60, 40, 1988, 548, {}, {}};
  const char* files[] = {"sample14_L1_Amp0.1b.tif", "sample14_L3_Amp0.1b.tif", "sample14_L5_Amp0.1b.tif"};
  const double rms_tol[] = {0.010, 0.015, 0.020};
  for (int level = 0; level < 3; ++level) {
    const Image def = load_image(dir + "/" + files[level]);
    const PivField f = correlate(ref, def, make_grid(ref.width, ref.height, s), s);
    std::map<int, std::pair<double, int>> col;
    double vsum = 0, e2 = 0;
    int vn = 0;
    for (const auto& p : f.subsets) {
      ASSERT_TRUE(p.valid()) << files[level] << " at " << p.x << ", " << p.y << ": " << flag_name(p.flag);
      const int x = static_cast<int>(std::lround(p.x));
      col[x].first += p.u, col[x].second++;
      e2 += (p.u - truth.at(x)[level]) * (p.u - truth.at(x)[level]);
      vsum += p.v, ++vn;
    }
    double se = 0, sm = 0, tm = 0;
    std::vector<double> a, b;
    for (const auto& [x, su] : col) {
      if (x < 60 || x > 1988) continue;
      a.push_back(su.first / su.second), b.push_back(truth.at(x)[level]);
    }
    // "No single point": a point of the column-averaged curve u(x), as the other checks of this set.
    // (Single subsets scatter by 0.013 px rms here: the noise limit sqrt(2) sigma_n / sqrt(sum f_x^2)
    // of a 31 px subset with this image's noise, sigma_n = 3.5 grey levels; see results/piv.)
    double worst = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      se += (a[k] - b[k]) * (a[k] - b[k]), sm += a[k], tm += b[k];
      worst = std::max(worst, std::fabs(a[k] - b[k]));
    }
    const double rms = std::sqrt(se / a.size());
    sm /= a.size(), tm /= a.size();
    double cov = 0, va = 0, vb = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      cov += (a[k] - sm) * (b[k] - tm), va += (a[k] - sm) * (a[k] - sm), vb += (b[k] - tm) * (b[k] - tm);
    const double r = cov / std::sqrt(va * vb);
    EXPECT_LE(rms, rms_tol[level]) << files[level];
    EXPECT_GE(r, 0.98) << files[level];
    EXPECT_LE(std::fabs(vsum / vn), 0.01) << files[level];
    EXPECT_LE(worst, 0.05) << files[level];
    std::printf(
        "sinusoid %s: %zu columns, RMS %.4f px, r %.4f, mean v %.4f, worst column %.4f px; single subsets: "
        "%zu, RMS error %.4f px\n",
        files[level], a.size(), rms, r, vsum / vn, worst, f.subsets.size(), std::sqrt(e2 / f.subsets.size()));
    demcal::testing::report(std::string("PIV sinusoid ") + files[level] + ": RMS of column means", rms, 0.0,
                            rms_tol[level]);
  }
}

TEST(DicChallenge, Star2SpatialResolution) {
  REQUIRE_DATA("dicchallenge2_star2_noisy");
  const Image ref = load_image(dir + "/DIC_Challenge_Wave_Reference_Noisy.bmp");
  const Image def = load_image(dir + "/DIC_Challenge_Wave_Deformed_Noisy.bmp");
  PivSettings s;
  s.subset = 31;
  s.step = 5;
  s.roi = {20, 250, 1979, 250, {}, {}};
  s.cc_valid = 0.3;  // the noisy Star2 images correlate poorly at short periods; nothing is filled in
  const PivField f = correlate(ref, def, make_grid(ref.width, ref.height, s), s);
  auto p_of = [](double x) { return 10 + 140 * (x + 1) / 2000; };
  auto sinc = [](double t) { return t == 0 ? 1.0 : std::sin(M_PI * t) / (M_PI * t); };
  double ratio = 0, usum = 0;
  int n = 0;
  for (const auto& p : f.subsets) {
    if (!p.valid() || p.x < 1000) continue;
    ratio += p.v / (0.5 * sinc(31 / p_of(p.x)) * std::cos(2 * M_PI * (p.y - 250) / p_of(p.x)));
    usum += p.u, ++n;
  }
  ASSERT_GT(n, 150);  // row 250, x = 1000 ... 1979 every 5 px
  ratio /= n;
  EXPECT_GE(ratio, 0.95);
  EXPECT_LE(ratio, 1.05);
  EXPECT_LE(std::fabs(usum / n), 0.02);
  // DICe (subset 31, step 25) on the swapped pair: v_ours against -DISPLACEMENT_Y at its grid points
  // with x >= 1000 (x = 1005 ... 1955, y = 30 ... 455)
  PivSettings sd = s;
  sd.step = 25;
  sd.roi = {1005, 30, 1955, 455, {}, {}};
  sd.shape_order = 0;  // DICe ran translation only: like for like
  const PivField g = correlate(ref, def, make_grid(ref.width, ref.height, sd), sd);
  std::map<std::pair<int, int>, double> ours;
  for (const auto& p : g.subsets)
    if (p.valid()) ours[{static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))}] = p.v;
  std::ifstream in(dir + "/dice_reference_solution_SWAPPED_ref_def.txt");
  std::string line;
  std::getline(in, line);
  double se = 0;
  int m = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c;
    std::vector<double> r;
    while (std::getline(ss, c, ',')) r.push_back(std::atof(c.c_str()));
    if (r.size() < 5 || r[1] < 1000) continue;
    auto it = ours.find({static_cast<int>(std::lround(r[1])), static_cast<int>(std::lround(r[2]))});
    if (it == ours.end()) continue;
    se += (it->second + r[4]) * (it->second + r[4]), ++m;
  }
  ASSERT_GT(m, 600);  // DICe has 702 points with x >= 1000
  const double rms = std::sqrt(se / m);
  EXPECT_LE(rms, 0.02);
  std::printf(
      "Star2: %d points x >= 1000, mean v / (0.5 sinc(S/p)) = %.4f, mean u %.4f, RMS vs DICe %.4f px (%d points)\n", n,
      ratio, usum / n, rms, m);
  demcal::testing::report("PIV Star2 x >= 1000: v / (0.5 sinc(S/p))", ratio, 1.0, 0.05);
  demcal::testing::report("PIV Star2: RMS against DICe", rms, 0.0, 0.02);
}
