// SPDX-License-Identifier: GPL-3.0-or-later
// PIV on synthetic speckle with known displacement (tests/support/speckle.hpp): rigid sub-pixel
// translations, uniform strain, rotation and a smooth non-uniform field, noise-free 8-bit and with
// noise; sequences with reference updating. Each case prints a "PIVACC |" row, collected into
// results/piv/accuracy.md by scripts/piv_accuracy_report.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "piv/correlate.hpp"
#include "core/error.hpp"
#include "piv/sequence.hpp"
#include "support/speckle.hpp"

using namespace demcal;
using namespace demcal::piv;

namespace {

constexpr int kW = 256, kH = 256;
constexpr double kC = 127.5;  // image centre

struct Errors {
  double bias_u = 0, bias_v = 0, sd_u = 0, sd_v = 0, rms = 0, max = 0;
  int n = 0, invalid = 0;
};

using Field = std::function<void(double, double, double&, double&)>;

Errors errors(const PivField& f, const Field& truth) {
  Errors e;
  double su = 0, sv = 0, su2 = 0, sv2 = 0, s2 = 0;
  for (const auto& p : f.subsets) {
    if (!p.valid()) {
      ++e.invalid;
      continue;
    }
    double u, v;
    truth(p.x, p.y, u, v);
    const double eu = p.u - u, ev = p.v - v;
    su += eu, sv += ev, su2 += eu * eu, sv2 += ev * ev, s2 += eu * eu + ev * ev;
    e.max = std::max({e.max, std::fabs(eu), std::fabs(ev)});
    ++e.n;
  }
  e.bias_u = su / e.n, e.bias_v = sv / e.n;
  e.sd_u = std::sqrt(std::max(0.0, su2 / e.n - e.bias_u * e.bias_u));
  e.sd_v = std::sqrt(std::max(0.0, sv2 / e.n - e.bias_v * e.bias_v));
  e.rms = std::sqrt(s2 / e.n);
  return e;
}

void row(const std::string& what, double noise, const PivSettings& s, const Errors& e) {
  std::printf("PIVACC | %s | %.1f | %d | %d | %.4f | %.4f | %.4f | %.4f | %.4f | %d/%d\n", what.c_str(), noise,
              s.subset, s.shape_order, e.bias_u, e.bias_v, e.sd_u, e.sd_v, e.max, e.n, e.n + e.invalid);
}

PivSettings settings() {
  PivSettings s;
  s.subset = 31;
  s.step = 8;
  s.roi = {24, 24, kW - 25.0, kH - 25.0, {}, {}};
  return s;
}

const demcal::testing::Speckle& speckle() {
  static const demcal::testing::Speckle sp(kW, kH, 2.0, 0.6, 11);
  return sp;
}

Errors run(const Field& truth, double noise, const std::string& what, const PivSettings& s = settings()) {
  const auto& sp = speckle();
  const Image ref = sp.render([](double, double, double& u, double& v) { u = v = 0; }, noise, 1);
  const Image def = sp.render(truth, noise, 2);
  const PivField f = correlate(ref, def, make_grid(kW, kH, s), s);
  const Errors e = errors(f, truth);
  row(what, noise, s, e);
  return e;
}

}  // namespace

TEST(PivSpeckle, SubpixelTranslationsNoiseFree) {
  for (double t : {0.1, 0.25, 0.5, 0.75, 3.4}) {
    const Errors e =
        run([t](double, double, double& u, double& v) { u = t, v = -0.6 * t; }, 0.0,
            "translation (" + std::to_string(t).substr(0, 4) + ", " + std::to_string(-0.6 * t).substr(0, 5) + ") px");
    EXPECT_EQ(e.invalid, 0);
    EXPECT_LT(std::fabs(e.bias_u), 0.02) << t;  // the targets: bias and random error < 0.02 px
    EXPECT_LT(std::fabs(e.bias_v), 0.02) << t;
    EXPECT_LT(e.sd_u, 0.02) << t;
    EXPECT_LT(e.sd_v, 0.02) << t;
  }
}

TEST(PivSpeckle, UniformStrainRotationAndSmoothField) {
  const Errors strain =
      run([](double x, double y, double& u, double& v) { u = 0.01 * (x - kC), v = -0.005 * (y - kC); }, 0.0,
          "uniform strain exx 1e-2, eyy -5e-3");
  EXPECT_LT(strain.max, 0.02);
  const double th = 2.0 * M_PI / 180;
  const Errors rot = run(
      [th](double x, double y, double& u, double& v) {
        u = (std::cos(th) - 1) * (x - kC) - std::sin(th) * (y - kC);
        v = std::sin(th) * (x - kC) + (std::cos(th) - 1) * (y - kC);
      },
      0.0, "rotation 2 deg about the centre");
  EXPECT_LT(rot.max, 0.03);
  // u = 0.5 sin(2 pi x / 128): a subset of half-width h averages the field over its width, so a
  // first-order subset returns the amplitude times the mean of cos(k xi) over xi = -h..h
  // (0.91 here, about 1 - (k h)^2 / 6): measured against that attenuated field, the error is small.
  auto attenuation = [](double k) {
    double m = 0;
    for (int xi = -15; xi <= 15; ++xi) m += std::cos(k * xi);
    return m / 31;
  };
  const double ku = 2 * M_PI / 128, kv = 2 * M_PI / 160, au = attenuation(ku), av = attenuation(kv);
  const Field smooth = [](double x, double y, double& u, double& v) {
    u = 0.5 * std::sin(2 * M_PI * x / 128), v = 0.3 * std::cos(2 * M_PI * y / 160);
  };
  const Errors raw = run(smooth, 0.0, "smooth field u = 0.5 sin(2 pi x/128), v = 0.3 cos(2 pi y/160)");
  {
    const auto& sp = speckle();
    const PivSettings s = settings();
    const Image ref = sp.render([](double, double, double& u, double& v) { u = v = 0; }, 0.0, 1);
    const PivField f = correlate(ref, sp.render(smooth, 0.0, 2), make_grid(kW, kH, s), s);
    const Errors e = errors(f, [&](double x, double y, double& u, double& v) {
      u = au * 0.5 * std::sin(ku * x), v = av * 0.3 * std::cos(kv * y);
    });
    row("smooth field against its subset average (x " + std::to_string(au).substr(0, 5) + ", " +
            std::to_string(av).substr(0, 5) + ")",
        0.0, s, e);
    EXPECT_LT(e.rms, 0.01);
    EXPECT_LT(e.max, 0.02);
    EXPECT_GT(raw.rms, e.rms);  // the attenuation is what the raw comparison sees
  }
}

TEST(PivSpeckle, NoiseGivesTheExpectedRandomError) {
  // Random error of a subset: sigma_u = sqrt(2) sigma_n / sqrt(sum f_x^2) (Pan et al. 2013).
  const double sigma_n = 2.0;
  const auto& sp = speckle();
  const Image ref = sp.render([](double, double, double& u, double& v) { u = v = 0; }, 0.0, 1);
  double g2 = 0;
  int n = 0;
  for (int y = 24; y < kH - 24; ++y)
    for (int x = 24; x < kW - 24; ++x) g2 += 0.25 * std::pow(ref.at(x + 1, y) - ref.at(x - 1, y), 2), ++n;
  const double predicted = std::sqrt(2.0) * sigma_n / std::sqrt(31 * 31 * g2 / n);
  PivSettings s = settings();
  s.step = 16;  // independent-ish subsets
  const Errors e = run([](double, double, double& u, double& v) { u = 0.3, v = 0.2; }, sigma_n,
                       "translation (0.3, 0.2) px, noise 2 grey levels", s);
  std::printf("noise %.1f: sd u %.4f, sd v %.4f, predicted %.4f px\n", sigma_n, e.sd_u, e.sd_v, predicted);
  EXPECT_NEAR(e.sd_u, predicted, 0.35 * predicted);
  EXPECT_NEAR(e.sd_v, predicted, 0.35 * predicted);
  EXPECT_LT(std::fabs(e.bias_u), 0.01);
}

TEST(PivSpeckle, SequenceWithReferenceUpdatesStaysLagrangian) {
  // 6 frames of growing uniform strain; cc_min = 0.9999 forces a reference update at every frame
  // from the third on, so totals are accumulated over updated references at moving positions.
  const auto& sp = speckle();
  auto field = [](int k) {
    return
        [k](double x, double y, double& u, double& v) { u = 0.004 * k * (x - kC) + 0.6 * k, v = 0.003 * k * (y - kC); };
  };
  std::vector<Image> frames;
  for (int k = 0; k < 6; ++k) frames.push_back(sp.render(field(k), 0.0, 1));
  SequenceSettings ss;
  ss.piv = settings();
  ss.piv.step = 16;
  ss.cc_min = 0.9999;
  const SequenceResult r = track_sequence(
      6, [&](int k) { return frames[k]; }, ss);
  ASSERT_EQ(r.frames.size(), 6u);
  int updates = 0;
  for (const auto& f : r.frames) updates += f.reference_updated;
  EXPECT_GE(updates, 3);
  EXPECT_EQ(r.frames.back().reference, 4);
  // truth at the first-frame (material) positions: x = X + u(X) with the frame's field
  double worst = 0, worst_inc = 0;
  for (const auto& p : r.frames.back().points) {
    ASSERT_TRUE(p.valid());
    double u, v, u4, v4;
    field(5)(p.x0, p.y0, u, v);
    field(4)(p.x0, p.y0, u4, v4);
    worst = std::max({worst, std::fabs(p.u - u), std::fabs(p.v - v)});
    worst_inc = std::max({worst_inc, std::fabs(p.du - (u - u4)), std::fabs(p.dv - (v - v4))});
  }
  std::printf("sequence: %d reference updates, worst total error %.4f px, worst increment error %.4f px\n", updates,
              worst, worst_inc);
  EXPECT_LT(worst, 0.03);
  EXPECT_LT(worst_inc, 0.03);
}

TEST(PivSpeckle, BadSettingsAndFailingSeedAreReported) {
  PivSettings s = settings();
  s.subset = 3;
  EXPECT_THROW(make_grid(kW, kH, s), InputError);
  s = settings();
  const auto& sp = speckle();
  const Image ref = sp.render([](double, double, double& u, double& v) { u = v = 0; });
  Image flat = ref;
  std::fill(flat.pixels.begin(), flat.pixels.end(), 100.0f);
  try {
    correlate(ref, flat, make_grid(kW, kH, s), s);
    FAIL() << "a featureless image correlated";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seed subset does not correlate"), std::string::npos) << e.what();
  }
}

// A band that does not correlate (here a featureless stripe, in a sinkhole the shear band over the
// gate) cuts the grid in two: the propagation from the seed cannot cross it, and the subsets
// beyond it get a seed of their own instead of being left unreached.
TEST(PivSpeckle, SubsetsCutOffFromTheSeedGetTheirOwnSeed) {
  const auto& sp = speckle();
  const auto truth = [](double, double, double& u, double& v) { u = 1.3, v = -0.8; };
  const Image ref = sp.render([](double, double, double& u, double& v) { u = v = 0; }, 0.0, 1);
  Image def = sp.render(truth, 0.0, 2);
  for (int y = 0; y < kH; ++y)
    for (int x = 110; x < 150; ++x) def.pixels[static_cast<std::size_t>(y) * kW + x] = 128.0f;
  PivSettings s = settings();
  s.seed = Point2{40, 128};
  const PivField f = correlate(ref, def, make_grid(kW, kH, s), s);
  int beyond = 0, valid_beyond = 0, band = 0;
  double worst = 0;
  for (const auto& p : f.subsets) {
    if (p.x > 110 - 15 && p.x < 150 + 15) {  // the subset window touches the stripe
      band += !p.valid();
      continue;
    }
    if (p.x < 150) continue;
    ++beyond;
    if (!p.valid()) continue;
    ++valid_beyond;
    worst = std::max({worst, std::fabs(p.u - 1.3), std::fabs(p.v + 0.8)});
  }
  std::printf("beyond the stripe: %d of %d subsets valid, worst error %.4f px; %d invalid on the stripe\n",
              valid_beyond, beyond, worst, band);
  ASSERT_GT(beyond, 50);
  EXPECT_EQ(valid_beyond, beyond);
  EXPECT_LT(worst, 0.02);
  EXPECT_GT(band, 0) << "the stripe does not correlate";
  // the log says so (issue 30 item 9): the given seed, and the islands' own seeds
  EXPECT_TRUE(f.seeding.given);
  EXPECT_GE(f.seeding.extra_seeds, 1);
  EXPECT_NE(seed_text(f.seeding).find("for islands the propagation did not reach"), std::string::npos)
      << seed_text(f.seeding);
}

// What the log says about the seed (issue 30 item 9): a seed between nodes goes to the nearest
// node, and says how far; what the integer search found; a seed from the region's centre.
TEST(PivSpeckle, TheSeedReportSaysWhereItSeededAndWhatTheSearchFound) {
  const auto& sp = speckle();
  const auto truth = [](double, double, double& u, double& v) { u = 4.3, v = -2.6; };
  const Image ref = sp.render([](double, double, double& u, double& v) { u = v = 0; }, 0.0, 1);
  const Image def = sp.render(truth, 0.0, 2);
  PivSettings s = settings();
  s.seed = Point2{101.0, 99.0};  // between the nodes of step 8 (x 24, 32, ...; y 24, 32, ...)
  const PivField f = correlate(ref, def, make_grid(kW, kH, s), s);
  const SeedReport& r = f.seeding;
  ASSERT_GE(r.subset, 0);
  EXPECT_TRUE(r.given);
  EXPECT_EQ(r.x, 104.0);
  EXPECT_EQ(r.y, 96.0);
  EXPECT_NEAR(r.moved_px, std::hypot(3.0, 3.0), 1e-12);
  EXPECT_TRUE(r.searched);
  EXPECT_EQ(r.search_du, 4);
  EXPECT_EQ(r.search_dv, -3);
  EXPECT_EQ(r.extra_seeds, 0);
  const std::string t = seed_text(r);
  EXPECT_NE(t.find("seed (104.0, 96.0) px (the subset nearest the given (101.0, 99.0), 4.2 px away)"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("integer search (+4, -3) px"), std::string::npos) << t;
  EXPECT_NE(t.find("no extra seeds"), std::string::npos) << t;
  PivSettings c = settings();  // no seed: the node nearest the region's centre
  const PivField g = correlate(ref, def, make_grid(kW, kH, c), c);
  EXPECT_FALSE(g.seeding.given);
  EXPECT_EQ(g.seeding.tries, 1);
  EXPECT_NE(seed_text(g.seeding).find("(the subset nearest the region's centre)"), std::string::npos)
      << seed_text(g.seeding);
}
