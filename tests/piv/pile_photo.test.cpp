// SPDX-License-Identifier: GPL-3.0-or-later
// The angle of repose from a side photograph (piv/pile_photo) against demcal's silhouette
// estimator on the same pile: synthetic photographs of piles of known silhouette angle, lit from one
// side, blurred, with sensor noise and a camera tilted by up to 2 deg, must read within 0.5 deg of
// the estimator's view along y. And the clear errors: no scale, no floor line, no pile, a flank
// shorter than three grains.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "core/error.hpp"
#include "measure/angle_of_repose.hpp"
#include "engine/study_config.hpp"
#include "piv/pile_photo.hpp"
#include "support/report.hpp"

namespace fs = std::filesystem;
using namespace demcal;

namespace {

// A conical pile of ~4,000 spheres (d = 1.8-3.0 mm) with flanks at `deg`, axis at x = y = 0.
measure::PileParticles cone(double deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double R = 0.045, H = R * std::tan(deg * M_PI / 180);
  measure::PileParticles p;
  while (p.x.size() < 4000) {
    const double x = (2 * u(rng) - 1) * R, y = (2 * u(rng) - 1) * R, z = u(rng) * H, rho = std::hypot(x, y);
    const double r = 0.5 * (1.8e-3 + 1.2e-3 * u(rng));
    if (z + r > (R - rho) * std::tan(deg * M_PI / 180) || z < r) continue;
    p.x.push_back({x, y, z});
    p.radius.push_back(r);
  }
  return p;
}

}  // namespace

TEST(PilePhoto, ReadsTheSilhouetteAngleOfSyntheticPhotographsWithin05Deg) {
  const fs::path d = fs::temp_directory_path() / ("demcal_photo_" + std::to_string(::getpid()));
  fs::create_directories(d);
  int k = 0;
  double worst = 0;
  for (double deg : {26.0, 33.0, 40.0})
    for (double tilt : {0.0, 1.5, -2.0}) {
      const measure::PileParticles p = cone(deg, 11 + k);
      measure::AngleOfReposeOptions o;
      o.views = 1;  // the view along y, as the camera sees it
      const measure::AngleOfRepose a = measure::angle_of_repose(p, o);
      double ref = 0;
      for (const auto& f : a.silhouette_flanks) ref += std::atan(std::fabs(f.slope)) * 180 / M_PI / 2;
      std::vector<double> x, z;
      for (const auto& c : p.x) x.push_back(c.x), z.push_back(c.z);
      piv::PhotoRender render;
      render.tilt_deg = tilt, render.seed = 5 + k;
      const std::string path = (d / ("pile" + std::to_string(k++) + ".png")).string();
      const piv::RenderedPhoto rp = piv::render_pile_photo(path, x, z, p.radius, render);
      piv::PilePhotoSpec s;
      s.path = path, s.m_per_px = rp.m_per_px, s.floor_line = rp.floor_line, s.grain_diameter = 2.4e-3;
      const piv::PilePhotoAngle m = piv::measure_pile_photo(s);
      worst = std::max(worst, std::fabs(m.mean_deg - ref));
      EXPECT_NEAR(m.mean_deg, ref, 0.5) << "cone " << deg << " deg, tilt " << tilt << " deg";
      EXPECT_NEAR(m.tilt_deg, tilt, 0.05);
    }
  demcal::testing::report("pile photo vs silhouette estimator: max |difference| over 9 photographs (deg)", worst, 0.0,
                          0.5);
  fs::remove_all(d);
}

TEST(PilePhoto, ClearErrors) {
  const fs::path d = fs::temp_directory_path() / ("demcal_photo_err_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const measure::PileParticles p = cone(30, 3);
  std::vector<double> x, z;
  for (const auto& c : p.x) x.push_back(c.x), z.push_back(c.z);
  const std::string path = (d / "pile.png").string();
  const piv::RenderedPhoto rp = piv::render_pile_photo(path, x, z, p.radius, {});
  auto error = [](const piv::PilePhotoSpec& s) {
    try {
      piv::measure_pile_photo(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  piv::PilePhotoSpec s;
  s.path = path, s.floor_line = rp.floor_line, s.grain_diameter = 2.4e-3;
  EXPECT_NE(error(s).find("no scale"), std::string::npos);
  s.scale_points = {0, 0, 100, 0}, s.scale_distance = 0.01;  // 1e-4 m per px, as rendered
  EXPECT_EQ(error(s), "(no error)");
  piv::PilePhotoSpec nf = s;
  nf.floor_line.clear();
  EXPECT_NE(error(nf).find("no floor line"), std::string::npos);
  piv::PilePhotoSpec big = s;
  big.grain_diameter = 0.02;  // 2 cm grains: the flanks span less than three
  EXPECT_NE(error(big).find("less than three grain diameters"), std::string::npos);
  piv::PilePhotoSpec light = s;
  light.dark_pile = false;  // the background is taken for the pile
  EXPECT_NE(error(light), "(no error)");
  piv::PilePhotoSpec none = s;
  none.path = (d / "missing.png").string();
  EXPECT_NE(error(none).find("no such file"), std::string::npos);
  fs::remove_all(d);
}

TEST(PilePhoto, AStudyTakesItsTargetAngleFromThePhoto) {
  const fs::path d = fs::temp_directory_path() / ("demcal_photo_study_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const measure::PileParticles p = cone(31, 9);
  std::vector<double> x, z;
  for (const auto& c : p.x) x.push_back(c.x), z.push_back(c.z);
  piv::PhotoRender render;
  render.tilt_deg = 1.0;
  const piv::RenderedPhoto rp = piv::render_pile_photo((d / "lab.png").string(), x, z, p.radius, render);
  char photo[256];
  std::snprintf(photo, sizeof photo, "[photo]\nm_per_px = %g\nfloor_line = [%g, %g, %g, %g]\ngrain_diameter = 2.4e-3\n",
                rp.m_per_px, rp.floor_line[0], rp.floor_line[1], rp.floor_line[2], rp.floor_line[3]);
  const std::string study = std::string("[calibration]\ntarget_photo = \"lab.png\"\n") + photo +
                            "[[parameter]]\nname = \"rolling_friction\"\nlo = 0.05\nhi = 1\n";
  const auto c = engine::load_study_text(study, (d / "study.toml").string());
  piv::PilePhotoSpec s;
  s.path = (d / "lab.png").string(), s.m_per_px = rp.m_per_px, s.floor_line = rp.floor_line, s.grain_diameter = 2.4e-3;
  const piv::PilePhotoAngle a = piv::measure_pile_photo(s);
  ASSERT_EQ(c.stages.size(), 1u);
  EXPECT_DOUBLE_EQ(c.stages[0].target_aor, a.mean_deg);
  EXPECT_DOUBLE_EQ(c.target_standard_error, a.standard_error);
  EXPECT_NE(c.target_note.find("target from the photo"), std::string::npos);
  auto error_of = [&](const std::string& text) {
    try {
      engine::load_study_text(text, (d / "study.toml").string());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error_of("[calibration]\ntarget_aor = 30\ntarget_photo = \"lab.png\"\n" + std::string(photo))
                .find("give target_aor or target_photo, not both"),
            std::string::npos);
  EXPECT_NE(error_of(photo).find("a [photo] table needs [calibration] target_photo"), std::string::npos);
  EXPECT_NE(error_of("[calibration]\ntarget_photo = \"lab.png\"\n").find("needs a [photo] table"), std::string::npos);
  fs::remove_all(d);
}
