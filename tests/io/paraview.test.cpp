// SPDX-License-Identifier: GPL-3.0-or-later
// What ParaView opens beside the particles (io/paraview.hpp, io/snapshot.hpp): walls as surfaces
// (a plate loses its hole's area once the gate opens, a lifted cylinder sits where it was lifted
// to, a removed wall is gone), force chains between the two centres also across a periodic
// boundary, grids as structured grids with one time value per frame, and `demcal run` counting
// displacements from the gate opening.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/hdf5_file.hpp"
#include "io/paraview.hpp"
#include "sim/simulation.hpp"
#include "support/run_demcal.hpp"
#include "walls/wall.hpp"

using namespace demcal;
namespace fs = std::filesystem;
using demcal::testing::slurp;

namespace {

double area(const io::WallSurfaces& s) {
  double a = 0;
  for (std::size_t t = 0; t < s.triangles.size(); t += 3) {
    const Vec3 &p = s.points[s.triangles[t]], &q = s.points[s.triangles[t + 1]], &r = s.points[s.triangles[t + 2]];
    a += 0.5 * norm(cross(q - p, r - p));
  }
  return a;
}

}  // namespace

TEST(ParaView, WallsAreSurfacesAtTheirPositionAndAPlateLosesItsOpenHole) {
  World w;
  w.domain.lo = {-0.1, -0.1, -0.1}, w.domain.hi = {0.1, 0.1, 0.1};
  Wall plate = make_plate("floor", {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.05, 0.01, 0);
  plate.has_hole = true, plate.hole_half_u = 0.01, plate.hole_half_v = 0.01, plate.hole_open_time = 1.0;
  w.walls.push_back(plate);
  Wall cyl = make_cylinder("cylinder", {0, 0, 0}, {0, 0, 1}, 0.02, 0.03, 0);
  cyl.motion.velocity = {0, 0, 0.01}, cyl.motion.start = 0.0;
  w.walls.push_back(cyl);
  w.time = 0.5;  // gate closed, cylinder lifted by 5 mm
  io::WallSurfaces s = io::wall_surfaces(w);
  double plate_area = 0, zmin_cyl = INFINITY;
  {
    io::WallSurfaces only;
    for (std::size_t t = 0; t < s.wall.size(); ++t)
      if (s.wall[t] == 0)
        for (int k = 0; k < 3; ++k) only.triangles.push_back(s.triangles[3 * t + k]);
    only.points = s.points;
    plate_area = area(only);
    for (std::size_t t = 0; t < s.wall.size(); ++t)
      if (s.wall[t] == 1)
        for (int k = 0; k < 3; ++k) zmin_cyl = std::min(zmin_cyl, s.points[s.triangles[3 * t + k]].z);
  }
  EXPECT_NEAR(plate_area, 0.1 * 0.02, 1e-12);  // closed: the whole plate
  EXPECT_NEAR(zmin_cyl, 0.005, 1e-12);         // the cylinder's rim where the lift has taken it
  w.time = 1.5;                                // the gate is open, the cylinder at 15 mm
  w.walls[1].remove_time = 1.2;                // ... and removed
  s = io::wall_surfaces(w);
  EXPECT_NEAR(area(s), 0.1 * 0.02 - 0.02 * 0.02, 1e-12);
  for (double id : s.wall) EXPECT_EQ(id, 0.0) << "a removed wall is not drawn";
}

TEST(ParaView, WallSurfacesEndAtTheDomainsFaces) {
  // a 7.5 mm periodic slab, 100 mm wide and 100 mm high: a plane was drawn as a 0.17 m square, a plate
  // longer than the slab is thick beyond its faces (issue 30 item 3)
  World w;
  w.domain.lo = {-0.05, 0.0, 0.0}, w.domain.hi = {0.05, 0.0075, 0.1};
  w.domain.periodic = {false, true, false};
  w.walls.push_back(make_plane("left", {-0.05, 0, 0}, {1, 0, 0}, 0));  // on the domain's face
  w.walls.push_back(make_plate("floor", {0, 0.00375, 0.02}, {0, 0, 1}, {1, 0, 0}, 0.03, 0.02, 0));
  w.walls.push_back(make_plane("tilted", {0, 0, 0.05}, (1 / std::sqrt(2.0)) * Vec3{0, 1, 1}, 0));  // across the slab
  const io::WallSurfaces s = io::wall_surfaces(w);
  std::vector<io::WallSurfaces> each(3);
  for (std::size_t t = 0; t < s.wall.size(); ++t) {
    auto& one = each[static_cast<std::size_t>(s.wall[t])];
    for (int k = 0; k < 3; ++k) one.triangles.push_back(s.triangles[3 * t + k]);
  }
  for (auto& one : each) one.points = s.points;
  for (const Vec3& p : s.points)
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p[a], w.domain.lo[a] - 1e-12) << "axis " << a;
      EXPECT_LE(p[a], w.domain.hi[a] + 1e-12) << "axis " << a;
    }
  EXPECT_NEAR(area(each[0]), 0.0075 * 0.1, 1e-12);                   // the domain's whole face
  EXPECT_NEAR(area(each[1]), 0.06 * 0.0075, 1e-12);                  // the plate, cut at the slab's faces
  EXPECT_NEAR(area(each[2]), 0.1 * 0.0075 * std::sqrt(2.0), 1e-12);  // a band across the slab
}

TEST(ParaView, ForceChainsJoinTheTwoCentresAlsoAcrossAPeriodicBoundary) {
  Simulation sim;
  Domain d;
  d.lo = {0, 0, 0}, d.hi = {0.02, 0.01, 0.01};
  d.periodic = {true, false, false};
  sim.set_domain(d);
  const MaterialId sand = sim.add_material({"sand", 3e8, 0.3, 2650});
  sim.set_interaction(sand, sand, {.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3});
  // two spheres of 1 mm radius overlapping by 0.1 mm through the periodic x boundary
  sim.add_particles({{{0.0009, 0.005, 0.005}, 0.001, sand.index, {}, {}},
                     {{0.0200 - 0.001, 0.005, 0.005}, 0.001, sand.index, {}, {}}});
  sim.run_for(1e-5);  // a few steps: the pair list and the contact exist
  const io::ForceChains c = io::force_chains(sim.world());
  ASSERT_EQ(c.normal_force.size(), 1u);
  EXPECT_GT(c.normal_force[0], 0.0);
  // the centres' distance through the boundary (the spheres have moved apart a little since)
  const auto& x = sim.world().particles.x;
  const double through = norm(Vec3{x[0].x + 0.02 - x[1].x, x[0].y - x[1].y, x[0].z - x[1].z});
  EXPECT_LT(through, 0.002);
  EXPECT_NEAR(norm(c.ends[1] - c.ends[0]), through, 1e-12) << "the segment spans the contact, not the box";
}

TEST(ParaView, GridSeriesHaveOneTimeValuePerFrame) {
  const fs::path d = demcal::testing::fresh_dir("demcal_grid_series");
  io::GridSeriesWriter w((d / "g").string());
  measure::DisplacementGrid g = measure::make_displacement_grid(-0.01, 0.0, 0.005, 0.005, 5, 3);
  for (std::size_t k = 0; k < g.u.size(); ++k) g.u[k] = 1e-3 * k, g.w[k] = -2e-3 * k, g.valid[k] = 1;
  w.write(0.0, g);
  w.write(0.01, g, {{"exx", std::vector<double>(15, 0.5)}});
  w.write(0.01, g, {{"exx", std::vector<double>(15, 0.7)}});  // same time: replaces the previous frame
  EXPECT_EQ(w.count(), 2);
  const std::string x = slurp(d / "g.xdmf");
  EXPECT_NE(x.find("<Time Value=\"0\"/>"), std::string::npos);
  EXPECT_NE(x.find("<Time Value=\"0.01\"/>"), std::string::npos);
  EXPECT_EQ(x.find("frame_000002"), std::string::npos);
  EXPECT_NE(x.find("Dimensions=\"3 1 5\""), std::string::npos) << x;
  const io::H5File f((d / "g.h5").string(), io::H5File::Mode::Read);
  EXPECT_EQ(f.read_doubles("/frame_000001/exx").at(0), 0.7);
  EXPECT_EQ(f.read_vec3s("/frame_000001/displacement").at(4).z, g.w[4]);
  measure::DisplacementGrid bad = g;
  bad.u.pop_back();
  EXPECT_THROW(w.write(0.02, bad), InputError);
}

TEST(ParaView, ARunCountsDisplacementsFromTheGateOpeningAndWritesWallsAndChains) {
  const char* src = std::getenv("DEMCAL_SOURCE_DIR");
  if (!src) GTEST_SKIP() << "DEMCAL_SOURCE_DIR not set (run through ctest)";
  const fs::path d = demcal::testing::fresh_dir("demcal_paraview_run");
  std::string cfg = slurp(fs::path(src) / "tests" / "fixtures" / "tiny_trapdoor.toml");
  std::ofstream(d / "scene.toml") << cfg;
  const auto r =
      demcal::testing::run_demcal("run " + (d / "scene.toml").string() + " -o " + (d / "out").string() + " -t 1 -q");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"snapshots.xdmf", "snapshots_walls.xdmf", "snapshots_chains.xdmf"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  // the snapshot at the gate opening: every displacement zero; before it, the fill had moved
  const io::H5File h((d / "out" / "snapshots.h5").string(), io::H5File::Mode::Read);
  std::string stages = slurp(d / "out" / "stages.csv");
  const auto at = stages.find("\"open gate\",open_hole,");
  ASSERT_NE(at, std::string::npos) << stages;
  const double t_open = std::stod(stages.substr(at + std::string("\"open gate\",open_hole,").size()));
  int checked = 0;
  double moved_before = 0;
  for (int k = 0;; ++k) {
    char g[32];
    std::snprintf(g, sizeof g, "/snapshot_%06d", k);
    if (!h.exists(g)) break;
    const double t = h.attr_double(g, "time");
    double m = 0;
    for (const Vec3& u : h.read_vec3s(std::string(g) + "/displacement")) m = std::max(m, norm(u));
    const bool at_open = std::fabs(t - t_open) < 1e-6;  // stages.csv prints 6 digits
    if (at_open) {
      EXPECT_EQ(m, 0.0) << "displacements count from the gate opening";
      ++checked;
    }
    if (t < t_open && !at_open) moved_before = std::max(moved_before, m);
    if (t > t_open && !at_open) {
      EXPECT_GT(h.read_doubles(std::string(g) + "/chains/normal_force").size(), 10u);
      EXPECT_GT(h.read_doubles(std::string(g) + "/walls/wall").size(), 2u);
    }
  }
  EXPECT_EQ(checked, 1);
  EXPECT_GT(moved_before, 1e-3) << "before the opening, from insertion";
  // a stage name that is not one is refused, naming the stages
  std::string bad = cfg;
  const auto o = bad.find("[output]");
  ASSERT_NE(o, std::string::npos);
  bad.insert(bad.find('\n', o) + 1, "displacement_from = \"opn gate\"\n");
  std::ofstream(d / "bad.toml") << bad;
  const auto b =
      demcal::testing::run_demcal("run " + (d / "bad.toml").string() + " -o " + (d / "bad").string() + " -q");
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.output.find("'opn gate' is not a stage"), std::string::npos) << b.output;
}
