// SPDX-License-Identifier: GPL-3.0-or-later
// Scene files: the embedded default parses and runs; mistakes are reported with file, key, value
// and what was expected.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/scene_config.hpp"

using namespace demcal;

namespace {

std::string error_of(const std::string& text) {
  try {
    io::load_scene_text(text, "test.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kMinimal = R"(
[domain]
lo = [0, 0, 0]
hi = [0.1, 0.1, 0.1]
[[material]]
name = "sand"
youngs_modulus = 3e8
poisson_ratio = 0.3
density = 2650
[[interaction]]
materials = ["sand", "sand"]
restitution = 0.2
friction = 0.4
[[stage]]
name = "wait"
action = "run"
duration = 0.001
)";

}  // namespace

TEST(SceneConfig, EmbeddedDefaultParses) {
  io::Scene s = io::load_scene_text(io::default_scene_text(), "default");
  EXPECT_EQ(s.stages.size(), 6u);
  EXPECT_EQ(s.stages.front().action, io::StageAction::Insert);
  EXPECT_EQ(s.sim.world().walls.size(), 5u);  // 4 box planes (open top and bottom) + floor plate
}

TEST(SceneConfig, MinimalSceneParses) {
  io::Scene s = io::load_scene_text(kMinimal, "test.toml");
  EXPECT_EQ(s.sim.world().materials.size(), 1u);
}

TEST(SceneConfig, ErrorsNameFileKeyValueAndExpectation) {
  std::string t = kMinimal;
  EXPECT_EQ(error_of(t + "[output]\ncolour = 1\n"),
            "test.toml [output]: unknown key 'colour' (allowed here: checkpoint_interval, contacts, directory, "
            "displacement_from, snapshot_interval)");
  std::string bad = t;
  bad.replace(bad.find("poisson_ratio = 0.3"), 19, "poisson_ratio = 0.7");
  EXPECT_EQ(error_of(bad), "test.toml [[material]] #1, key 'poisson_ratio': value 0.7 is out of range [0, 0.5]");
  bad = t;
  bad.replace(bad.find("[\"sand\", \"sand\"]"), 16, "[\"sand\", \"glass\"]");
  EXPECT_EQ(error_of(bad), "test.toml [[interaction]] #1: unknown material 'glass' (defined: sand)");
  bad = t;
  bad.replace(bad.find("action = \"run\""), 14, "action = \"jump\"");
  EXPECT_NE(error_of(bad).find("key 'action': 'jump' is not a stage action"), std::string::npos);
  EXPECT_NE(error_of("[domain\n").find("test.toml:1:"), std::string::npos);
}

// Issue 30 item 20: silent nonsense in scenes, each now refused with what is wrong and where.
// The work a scene may take, estimated when it is read (issue 30 item 19): the embedded default
// job is far below the limit; a settle of 1e4 s is above it and refused unless --large is given.
TEST(SceneConfig, TheWorkIsEstimatedWhenReadAndLargeWorkNeedsLarge) {
  const io::Scene d = io::load_scene_text(io::default_scene_text(), "default");
  ASSERT_TRUE(std::isfinite(d.work.particle_steps));
  EXPECT_GT(d.work.particles, 1000);
  EXPECT_GT(d.work.steps, 1e4);
  EXPECT_LT(d.work.particle_steps, 1e-2 * io::kMaxParticleSteps);
  EXPECT_NO_THROW(io::check_work(d, false));
  std::string text = io::default_scene_text();
  const std::string settle = "max_time = ";
  const auto at = text.find(settle);
  ASSERT_NE(at, std::string::npos);
  text.replace(at + settle.size(), text.find('\n', at) - at - settle.size(), "1e4");
  const std::string snap = "snapshot_interval = ";
  const auto sn = text.find(snap);
  ASSERT_NE(sn, std::string::npos);
  text.replace(sn + snap.size(), text.find_first_of(" \n", sn + snap.size()) - sn - snap.size(), "10");
  const io::Scene big = io::load_scene_text(text, "big.toml");
  EXPECT_GT(big.work.particle_steps, io::kMaxParticleSteps);
  try {
    io::check_work(big, false);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("big.toml: the stages may take up to"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("or pass --large"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(io::check_work(big, true));
}

TEST(SceneConfig, DuplicateNamesAndPairsAndAnInvertedSettleAreRefused) {
  const std::string t = kMinimal;
  EXPECT_NE(error_of(t + "[[interaction]]\nmaterials = [\"sand\", \"sand\"]\nrestitution = 0.5\nfriction = 0.1\n")
                .find("[[interaction]] #2, key 'materials': a second [[interaction]] for (sand, sand), after #1"),
            std::string::npos);
  const std::string plane =
      "[[wall]]\nname = \"floor\"\ntype = \"plane\"\nmaterial = \"sand\"\npoint = [0, 0, 0]\n"
      "normal = [0, 0, 1]\n";
  EXPECT_EQ(error_of(t + plane), "(no error)");
  EXPECT_NE(error_of(t + plane + plane).find("[[wall]] #2, key 'name': 'floor' names wall #1 already"),
            std::string::npos);
  EXPECT_NE(error_of(t + "[[stage]]\nname = \"rest\"\naction = \"settle\"\nmax_time = 0.1\nmin_time = 0.5\n")
                .find("key 'min_time': 0.5 s is above max_time = 0.1 s"),
            std::string::npos);
  // two walls in one plane that overlap (issue 30 item 20: read silently; a sphere there felt both)
  const auto named = [](std::string w, const std::string& name) { return w.replace(w.find("floor"), 5, name); };
  EXPECT_NE(error_of(t + plane + named(plane, "floor2"))
                .find("[[wall]] #2, key 'point': 'floor2' lies in the plane of wall 'floor' and overlaps it"),
            std::string::npos);
  const auto plate = [](const std::string& name, double x) {
    return "[[wall]]\nname = \"" + name + "\"\ntype = \"plate\"\nmaterial = \"sand\"\ncenter = [" + std::to_string(x) +
           ", 0.005, 0]\nnormal = [0, 0, 1]\naxis_u = [1, 0, 0]\nhalf_u = 0.005\nhalf_v = 0.005\n";
  };
  EXPECT_EQ(error_of(t + plate("left", 0.005) + plate("right", 0.015)), "(no error)") << "side by side is fine";
  EXPECT_NE(error_of(t + plate("left", 0.005) + plate("over", 0.008)).find("'over' lies in the plane of wall 'left'"),
            std::string::npos);
  EXPECT_NE(error_of(t + plane + plate("gate", 0.005)).find("'gate' lies in the plane of wall 'floor'"),
            std::string::npos);
}
