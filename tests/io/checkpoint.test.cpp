// Checkpoint-restore: a restored run continues bit for bit (same thread count), through
// neighbour rebuilds, spatial sorts, removal through a sink, a gate opening and a moving wall.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"

#include "io/checkpoint.hpp"
#include "sim/insertion.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

Simulation scene() {
  Simulation s = make_sim({0.2, 0.4, 0.3}, 0.0, {0, 0, -9.81}, 0.05);
  Settings st = s.world().settings;
  st.dt = 0.0;
  st.threads = 2;
  st.sort_every = 3;
  s.set_settings(st);
  const int acrylic = s.add_material({"acrylic", 3e8, 0.3, 1190});
  s.set_interaction(0, acrylic, {0.3, 0.5, 0.2, true});
  for (Wall& w : make_box("box", {-0.02, 0, -0.04}, {0.02, 0.0075, 0.04}, acrylic, true, true)) s.add_wall(w);
  Wall floor = make_plate("floor", {0, 0.00375, 0}, {0, 0, 1}, {1, 0, 0}, 0.02, 0.00375, acrylic);
  floor.has_hole = true;
  floor.hole_half_u = 0.005;
  floor.hole_half_v = 0.00375;
  floor.hole_open_time = 0.02;
  s.add_wall(floor);
  Wall paddle = make_plane("paddle", {-0.02, 0, 0}, {1, 0, 0}, acrylic);
  paddle.motion = {{0.05, 0, 0}, 0.025, 0.03};
  s.add_wall(paddle);
  s.add_sink({"below", {-0.05, -0.05, -0.05}, {0.05, 0.05, -0.01}});
  InsertSpec in;
  in.material = "sand";
  in.sizes = {1.8e-3, 3.0e-3, {}, {}};
  in.region.lo = {-0.02, 0, 0.0};
  in.region.hi = {0.02, 0.0075, 0.035};
  in.count = 300;
  insert_particles(s, in);
  return s;
}

}  // namespace

TEST(Checkpoint, RestoredRunContinuesBitForBit) {
  const std::string path = (std::filesystem::temp_directory_path() / "demcal_ckpt_test.h5").string();
  Simulation a = scene();
  a.run_steps(6000);  // settling
  io::write_checkpoint(path, a.world(), {"config text", {{"stage", "3"}}});
  a.run_steps(20000);  // gate opens, paddle moves, particles leave
  io::CheckpointMeta meta;
  meta.extra = {{"stage", ""}};
  Simulation b(io::read_checkpoint(path, &meta));
  EXPECT_EQ(meta.config_text, "config text");
  EXPECT_EQ(meta.extra["stage"], "3");
  b.run_steps(20000);
  const World& wa = a.world();
  const World& wb = b.world();
  EXPECT_GT(wa.removed.size(), 0u);
  EXPECT_GT(wa.rebuilds, 10);
  ASSERT_EQ(wa.particles.size(), wb.particles.size());
  EXPECT_EQ(wa.step, wb.step);
  EXPECT_EQ(wa.time, wb.time);
  for (std::size_t i = 0; i < wa.particles.size(); ++i) {
    ASSERT_EQ(wa.particles.id[i], wb.particles.id[i]);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(wa.particles.x[i][k], wb.particles.x[i][k]) << i;
      ASSERT_EQ(wa.particles.v[i][k], wb.particles.v[i][k]) << i;
      ASSERT_EQ(wa.particles.omega[i][k], wb.particles.omega[i][k]) << i;
    }
  }
  ASSERT_EQ(wa.pairs.pairs(), wb.pairs.pairs());
  for (std::size_t k = 0; k < wa.pairs.pairs(); ++k) {
    ASSERT_EQ(wa.pairs.history[k].spring.x, wb.pairs.history[k].spring.x);
    ASSERT_EQ(wa.pairs.history[k].rolling_torque.y, wb.pairs.history[k].rolling_torque.y);
  }
  ASSERT_EQ(wa.removed.size(), wb.removed.size());
  std::filesystem::remove(path);
}

TEST(Checkpoint, RejectsFilesThatAreNotCheckpoints) {
  const std::string path = (std::filesystem::temp_directory_path() / "demcal_not_ckpt.h5").string();
  { std::ofstream(path) << "hello"; }
  try {
    io::read_checkpoint(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}
