// SPDX-License-Identifier: GPL-3.0-or-later
// Periodic boundaries in a run, observer hooks, the NaN guard, and snapshot output (HDF5 + XDMF).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/hdf5_file.hpp"
#include "io/snapshot.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

TEST(Periodic, CollisionAcrossTheBoundaryIsTheSameAsInside) {
  // Two spheres approaching each other through the periodic x boundary at x = +-0.05 give the
  // LIGGGHTS head-on restitution 0.198312878157 (contact-model.md 8.1), as they do in open space.
  const double R = 1.2e-3;
  Simulation s = make_sim({0.2, 0.4, 0.3}, 1e-6);
  Domain d = s.world().domain;
  d.periodic = {true, false, false};
  s.set_domain(d);
  s.add_particles({{{0.05 - R - 1e-7, 0, 0}, R, 0, {0.5, 0, 0}}, {{-0.05 + R + 1e-7, 0, 0}, R, 0, {-0.5, 0, 0}}});
  bool touched = false;
  for (int k = 0; k < 2000; ++k) {
    s.step();
    if (s.contact_count() > 0)
      touched = true;
    else if (touched)
      break;
  }
  ASSERT_TRUE(touched);
  const auto& P = s.world().particles;
  const int a = P.id[0] == 0 ? 0 : 1;  // the one that started at +x
  // In the image frame a is the left sphere: e = (v_b - v_a) / v_rel.
  EXPECT_NEAR((P.v[1 - a].x - P.v[a].x) / 1.0, 0.198312878157, 1e-10);
  // Positions are never wrapped: the +x sphere moved on past the boundary before bouncing back.
  EXPECT_GT(P.x[a].x, 0.05 - R - 1e-7);
}

TEST(Observers, CalledEveryNStepsWithTheWorld) {
  Simulation s = make_sim({}, 1e-6, {0, 0, -9.81});
  s.add_particles({{{0, 0, 0}, 1e-3, 0}});
  std::vector<std::int64_t> seen;
  s.add_observer(7, [&](const World& w) { seen.push_back(w.step); });
  s.run_steps(50);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{7, 14, 21, 28, 35, 42, 49}));
}

TEST(Stability, NonFiniteStateStopsWithTheStepAndParticle) {
  Simulation s = make_sim({}, 1e-6, {0, 0, NAN});
  s.add_particles({{{0, 0, 0}, 1e-3, 0}});
  try {
    s.run_steps(3);
    FAIL() << "no error";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite state at step 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("particle id 0"), std::string::npos) << e.what();
  }
}

TEST(Snapshots, Hdf5AndXdmfHoldTheParticlesAndContacts) {
  const auto dir = std::filesystem::temp_directory_path() / "demcal_snap_test";
  std::filesystem::create_directories(dir);
  const std::string stem = (dir / "snap").string();
  Simulation s = make_sim({}, 1e-6, {0, 0, -9.81});
  s.add_wall(make_plane("floor", {0, 0, -0.002}, {0, 0, 1}, 0));
  s.add_particles({{{0, 0, -0.001}, 1e-3, 0}, {{0, 0, 0.00099}, 1e-3, 0}});
  {
    io::SnapshotWriter w(stem, true);
    s.run_steps(10);
    w.write(s.world());
    s.run_steps(10);
    w.write(s.world());
    EXPECT_EQ(w.count(), 2);
  }
  io::H5File f(stem + ".h5", io::H5File::Mode::Read);
  const auto x = f.read_vec3s("/snapshot_000001/position");
  ASSERT_EQ(x.size(), 2u);
  const auto disp = f.read_vec3s("/snapshot_000001/displacement");
  EXPECT_LT(disp[0].z, 0.0);  // falling
  EXPECT_EQ(f.read_doubles("/snapshot_000001/radius")[0], 1e-3);
  const auto fn = f.read_doubles("/snapshot_000001/contacts/normal_force");
  EXPECT_EQ(fn.size(), 2u);  // the pair and the bottom sphere on the floor
  EXPECT_NEAR(f.attr_double("/snapshot_000001", "time"), 20e-6, 1e-15);
  std::ifstream xdmf(stem + ".xdmf");
  std::stringstream text;
  text << xdmf.rdbuf();
  EXPECT_NE(text.str().find("snap.h5:/snapshot_000001/displacement"), std::string::npos);
  EXPECT_NE(text.str().find("<Time Value=\"2.00000000000000"), std::string::npos) << text.str();
  // Appending (a resumed run) keeps the earlier entries.
  io::SnapshotWriter again(stem, true, true);
  EXPECT_EQ(again.count(), 2);
  std::filesystem::remove_all(dir);
}
