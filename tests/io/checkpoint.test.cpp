// SPDX-License-Identifier: GPL-3.0-or-later
// Checkpoint-restore: a restored run continues bit for bit (same thread count), through
// neighbour rebuilds, spatial sorts, removal through a sink, a gate opening, a moving wall and a
// shaken box.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "core/error.hpp"

#include "io/checkpoint.hpp"
#include "io/hdf5_file.hpp"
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
  const MaterialId acrylic = s.add_material({"acrylic", 3e8, 0.3, 1190});
  s.set_interaction(MaterialId{0}, acrylic, {.restitution = 0.3, .friction = 0.5, .rolling_friction = 0.2});
  for (Wall& w : make_box("box", {-0.02, 0, -0.04}, {0.02, 0.0075, 0.04}, acrylic.index, true, true)) s.add_wall(w);
  Wall floor = make_plate("floor", {0, 0.00375, 0}, {0, 0, 1}, {1, 0, 0}, 0.02, 0.00375, acrylic.index);
  floor.has_hole = true;
  floor.hole_half_u = 0.005;
  floor.hole_half_v = 0.00375;
  floor.hole_open_time = 0.02;
  s.add_wall(floor);
  Wall paddle = make_plane("paddle", {-0.02, 0, 0}, {1, 0, 0}, acrylic.index);
  paddle.motion = {{0.05, 0, 0}, 0.025, 0.03};
  s.add_wall(paddle);
  s.add_sink({"below", {-0.05, -0.05, -0.05}, {0.05, 0.05, -0.01}});
  s.shake_box({0, 0, 2e-4}, 50.0, 0.002, 2);  // shaken from 2 to 42 ms: across the checkpoint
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

namespace {

// A digest of everything a restored run uses: particle arrays, pair lists and histories, walls,
// sinks, removals, time and settings.
std::uint64_t digest(const World& w) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) h = (h ^ static_cast<const unsigned char*>(p)[k]) * 1099511628211ull;
  };
  auto vec = [&](const auto& v) { mix(v.data(), v.size() * sizeof(v[0])); };
  w.particles.for_each_named([&](const char*, const auto& a) { vec(a); });
  vec(w.x_ref), vec(w.pairs.offset), vec(w.pairs.partner), vec(w.pairs.history), vec(w.pairs.touching),
      vec(w.pairs.shift);
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& x = w.walls[k];
    for (double v :
         {x.point.x, x.point.y, x.point.z, x.normal.x, x.normal.y, x.normal.z, x.half_u, x.half_v, x.hole_half_u,
          x.hole_open_time, x.motion.velocity.x, x.motion.start, x.motion.stop, x.remove_time})
      mix(&v, sizeof v);
    mix(&x.material, sizeof x.material);
    vec(w.wall_history[k]), vec(w.wall_touching[k]), vec(w.wall_candidates[k]);
  }
  for (const auto& r : w.removed) mix(&r, sizeof r);
  for (double v : {w.time, w.dt, w.skin, w.settings.gravity.z, w.domain.lo.x, w.domain.hi.z}) mix(&v, sizeof v);
  mix(&w.step, sizeof w.step), mix(&w.next_id, sizeof w.next_id);
  for (const auto& row : w.interactions)
    for (const auto& i : row) mix(&i, sizeof i);
  return h;
}

}  // namespace

// Issue 13, item 8: 37 of 40 random single-bit flips of a checkpoint were accepted without
// notice. Now every flip is either refused by name (the checksum the writer appends to the file,
// then the length and index checks) or lands where it changes nothing the run uses.
TEST(Checkpoint, DamagedFilesAreRefusedByNameOrChangeNothing) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("demcal_ckpt_flip_" + std::to_string(::getpid()) + ".h5")).string();
  Simulation a = scene();
  a.run_steps(3000);
  io::write_checkpoint(path, a.world());
  const std::uint64_t good = digest(io::read_checkpoint(path));
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::mt19937_64 rng(13);
  int refused = 0, harmless = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::string b = bytes;
    const std::size_t bit = rng() % (8 * b.size());
    b[bit / 8] = static_cast<char>(b[bit / 8] ^ (1 << (bit % 8)));
    std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
    try {
      const World w = io::read_checkpoint(path);
      EXPECT_EQ(digest(w), good) << "bit " << bit << " of " << 8 * b.size() << " was accepted and changed the state";
      ++harmless;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      ++refused;
    }
  }
  std::printf("40 single-bit flips: %d refused by name, %d in bytes the state does not use\n", refused, harmless);
  EXPECT_GT(refused, 20);
  std::filesystem::remove(path);
}

TEST(Checkpoint, OutOfRangeIndicesAndNonFiniteValuesAreRefused) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("demcal_ckpt_bad_" + std::to_string(::getpid()) + ".h5")).string();
  Simulation a = scene();
  a.run_steps(500);
  const std::size_t n = a.world().particles.size();
  auto refused_with = [&](const std::string& what, auto&& damage) {
    io::write_checkpoint(path, a.world());
    {
      io::H5File f(path, io::H5File::Mode::ReadWrite);
      damage(f);
      f.close();
    }
    try {
      io::read_checkpoint(path);
      ADD_FAILURE() << what << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused_with("/pairs/partner", [&](io::H5File& f) {
    auto p = f.read_ints("/pairs/partner");
    ASSERT_FALSE(p.empty());
    p[p.size() / 2] = static_cast<int>(n + 5);
    f.write("/pairs/partner", p);
  });
  refused_with("/walls/0/candidates", [&](io::H5File& f) {
    auto c = f.read_ints("/walls/0/candidates");
    c.push_back(-3);
    f.write("/walls/0/candidates", c);
  });
  refused_with("/particles/x[7] is not finite", [&](io::H5File& f) {
    auto x = f.read_vec3s("/particles/x");
    x[7].y = std::nan("");
    f.write("/particles/x", x);
  });
  refused_with("/particles/radius holds", [&](io::H5File& f) {
    auto r = f.read_doubles("/particles/radius");
    r.pop_back();
    f.write("/particles/radius", r);
  });
  std::filesystem::remove(path);
}
