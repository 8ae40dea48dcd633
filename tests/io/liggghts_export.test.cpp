// SPDX-License-Identifier: GPL-3.0-or-later
// LIGGGHTS export (io/liggghts_export.hpp): the data file holds every particle wrapped into the box
// (and copied along periodic axes), the STL floor covers exactly the plate minus its open hole, the
// deck carries the materials, pair parameters and time step exactly, and states that LIGGGHTS could
// not run the same way are refused. Where LIGGGHTS is installed, the deck is also run for a few steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/liggghts_export.hpp"
#include "support/scene.hpp"

using namespace demcal;
using namespace demcal::testing;

namespace {

namespace fs = std::filesystem;

// A trapdoor box like the sinkhole's, 60 mm wide, periodic across its 7.5 mm thickness.
Simulation trapdoor(double hole_open_time) {
  Simulation s = make_sim({0.2, 0.4, 0.3}, 2.5e-6, {0, 0, -9.81});
  Domain d;
  d.lo = {-0.031, 0.0, -0.01};
  d.hi = {0.031, 0.0075, 0.05};
  d.periodic = {false, true, false};
  s.set_domain(d);
  const MaterialId box = s.add_material({"box", 2e9, 0.25, 1190});
  s.set_interaction(MaterialId{0}, box, {.restitution = 0.3, .friction = 0.5, .rolling_friction = 0.1});
  s.add_wall(make_plane("left", {-0.03, 0, 0}, {1, 0, 0}, box.index));
  s.add_wall(make_plane("right", {0.03, 0, 0}, {-1, 0, 0}, box.index));
  Wall floor = make_plate("floor", {0, 0.00375, 0}, {0, 0, 1}, {1, 0, 0}, 0.03, 0.00475, box.index);
  floor.has_hole = true;
  floor.hole_half_u = 0.005;
  floor.hole_half_v = 0.00475;
  floor.hole_open_time = hole_open_time;
  s.add_wall(floor);
  s.add_sink({"below", {-0.031, 0.0, -0.01}, {0.031, 0.0075, -0.004}});
  std::vector<ParticleSpec> ps;
  for (int i = 0; i < 10; ++i)  // a row across, some centres outside [0, 7.5 mm) in y (never wrapped in demcal)
    ps.push_back({{-0.025 + 0.005 * i, -0.004 + 0.0015 * i, 0.0012 + 0.0001 * i},
                  0.0011 + 0.00002 * i,
                  0,
                  {0.01 * i, 0, -0.02},
                  {0, 1.5 * i, 0}});
  s.add_particles(ps);
  s.step();  // fixes the skin
  return s;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The lines of section `name` of a LIGGGHTS data file, split into numbers.
std::vector<std::vector<double>> section(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::vector<std::vector<double>> rows;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line == name) {
      inside = true;
      std::getline(in, line);
      continue;
    }
    if (!inside) continue;
    if (line.empty()) break;
    std::istringstream ls(line);
    std::vector<double> r;
    for (double v; ls >> v;) r.push_back(v);
    rows.push_back(r);
  }
  return rows;
}

struct Triangle {
  Vec3 a, b, c;
};
std::vector<Triangle> read_stl(const fs::path& p) {
  std::ifstream in(p);
  std::vector<Triangle> t;
  std::vector<Vec3> v;
  for (std::string word; in >> word;)
    if (word == "vertex") {
      Vec3 x;
      in >> x.x >> x.y >> x.z;
      v.push_back(x);
      if (v.size() == 3) t.push_back({v[0], v[1], v[2]}), v.clear();
    }
  return t;
}
double area(const std::vector<Triangle>& ts) {
  double a = 0;
  for (const auto& t : ts) a += 0.5 * norm(cross(t.b - t.a, t.c - t.a));
  return a;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  return d;
}

// Exports the open trapdoor into a fresh temporary directory `name`; returns that directory.
fs::path export_open_trapdoor(const Simulation& s, const std::string& name, long long steps, long long chunk,
                              int replicate) {
  const fs::path dir = fresh_dir(name);
  io::LiggghtsExportOptions o;
  o.directory = dir.string();
  o.steps = steps;
  o.chunk = chunk;
  o.replicate = replicate;
  io::export_liggghts(s.world(), o);
  return dir;
}

}  // namespace

TEST(LiggghtsExport, DataFileHoldsEveryParticleWrappedAndCopied) {
  const Simulation s = trapdoor(0.0);
  const World& w = s.world();
  const fs::path dir = fresh_dir("demcal_lx_data");
  io::LiggghtsExportOptions o;
  o.directory = dir.string();
  o.replicate = 2;
  const auto sum = io::export_liggghts(w, o);
  ASSERT_EQ(sum.atoms, 2 * w.particles.size());
  EXPECT_EQ(sum.atom_types, 2);
  const std::string text = slurp(dir / "data.demcal");
  EXPECT_NE(text.find("-0.004 0.05 zlo zhi"), std::string::npos) << "the box ends at the sink's face";
  EXPECT_NE(text.find("0 0.015 ylo yhi"), std::string::npos) << "two periods across";
  const auto atoms = section(text, "Atoms"), vels = section(text, "Velocities");
  ASSERT_EQ(atoms.size(), sum.atoms);
  ASSERT_EQ(vels.size(), sum.atoms);
  const std::size_t n = w.particles.size();
  for (std::size_t k = 0; k < sum.atoms; ++k) {
    const std::size_t i = k % n;  // copy k / n of slot i
    ASSERT_EQ(atoms[k].size(), 7u);
    EXPECT_EQ(atoms[k][0], static_cast<double>(k + 1));
    EXPECT_EQ(atoms[k][1], 1);
    EXPECT_EQ(atoms[k][2], 2 * w.particles.radius[i]);  // exact: %.17g where needed
    EXPECT_EQ(atoms[k][3], kRho);
    EXPECT_EQ(atoms[k][4], w.particles.x[i].x);
    EXPECT_EQ(atoms[k][6], w.particles.x[i].z);
    const double y = atoms[k][5], period = 0.0075;
    EXPECT_GE(y, (k / n) * period);
    EXPECT_LT(y, (k / n + 1) * period);
    const double shifts = (y - w.particles.x[i].y) / period;  // a whole number of periods
    EXPECT_NEAR(shifts, std::round(shifts), 1e-9);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(vels[k][1 + a], w.particles.v[i][a]);
      EXPECT_EQ(vels[k][4 + a], w.particles.omega[i][a]);
    }
  }
}

TEST(LiggghtsExport, FloorMeshIsThePlateLessItsOpenHole) {
  const Simulation s = trapdoor(1.0);                        // the gate is still closed at the exported time
  const double plate = 0.06 * 0.0075, hole = 0.01 * 0.0075;  // clipped to the period across y
  {
    const fs::path dir = fresh_dir("demcal_lx_closed");
    io::LiggghtsExportOptions o;
    o.directory = dir.string();
    const auto sum = io::export_liggghts(s.world(), o);
    EXPECT_EQ(sum.primitive_walls, 2);
    EXPECT_EQ(sum.meshes, 2);  // the floor and its gate, so that a deck can remove the gate
    EXPECT_NEAR(area(read_stl(dir / "wall_2.stl")), plate - hole, 1e-15);
    EXPECT_NEAR(area(read_stl(dir / "wall_2_gate.stl")), hole, 1e-15);
    const auto tris = read_stl(dir / "wall_2_gate.stl");
    for (const auto& t : tris)
      for (const Vec3& v : {t.a, t.b, t.c}) {
        EXPECT_EQ(v.z, 0.0);
        EXPECT_LE(std::abs(v.x), 0.005);
      }
  }
  {
    const fs::path dir = fresh_dir("demcal_lx_open");
    io::LiggghtsExportOptions o;
    o.directory = dir.string();
    o.open_holes = true;
    o.replicate = 3;
    const auto sum = io::export_liggghts(s.world(), o);
    EXPECT_EQ(sum.meshes, 1);
    EXPECT_EQ(sum.triangles, 4);
    EXPECT_FALSE(fs::exists(dir / "wall_2_gate.stl"));
    EXPECT_NEAR(area(read_stl(dir / "wall_2.stl")), 3 * (plate - hole), 1e-15);  // spans the three periods
  }
}

TEST(LiggghtsExport, DeckCarriesTheModelExactly) {
  const Simulation s = trapdoor(0.0);
  const fs::path dir = export_open_trapdoor(s, "demcal_lx_deck", 250, 100, 1);
  const std::string deck = slurp(dir / "in.demcal");
  auto has = [&](const std::string& line) { EXPECT_NE(deck.find(line + "\n"), std::string::npos) << line; };
  has("boundary        f p f");
  has("hard_particles  yes");  // the box material's 2e9 Pa: LIGGGHTS refuses E > 1e9 without it
  has("pair_style gran model hertz tangential history rolling_friction epsd2");
  has("fix mat1 all property/global youngsModulus peratomtype 300000000 2000000000");
  has("fix mat2 all property/global poissonsRatio peratomtype 0.3 0.25");
  has("fix mat3 all property/global coefficientRestitution peratomtypepair 2 0.2 0.3 0.3 0.5");
  has("fix mat4 all property/global coefficientFriction peratomtypepair 2 0.4 0.5 0.5 0.5");
  has("fix mat5 all property/global coefficientRollingFriction peratomtypepair 2 0.3 0.1 0.1 0");
  has("timestep 2.5e-06");
  has("fix gravi all gravity 9.81 vector 0 0 -1");
  has("fix w0 all wall/gran model hertz tangential history rolling_friction epsd2 primitive type 2 xplane -0.03");
  has("fix w1 all wall/gran model hertz tangential history rolling_friction epsd2 primitive type 2 xplane 0.03");
  has("fix m2 all mesh/surface file wall_2.stl type 2");
  has("fix meshwalls all wall/gran model hertz tangential history rolling_friction epsd2 mesh n_meshes 1 meshes m2");
  has("processors      * 1 1");
  has("variable chunks loop 3");  // 250 steps in chunks of 100: 3 chunks
  const auto at = deck.find("neighbor        ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(std::strtod(deck.c_str() + at + 16, nullptr), s.world().skin) << "the state's own skin, exactly";
}

TEST(LiggghtsExport, RefusesWhatLiggghtsCouldNotRunTheSameWay) {
  auto refused = [](World w, const std::string& why) {
    io::LiggghtsExportOptions o;
    o.directory = fresh_dir("demcal_lx_refused").string();
    try {
      io::export_liggghts(w, o);
      ADD_FAILURE() << "exported, expected a refusal mentioning '" << why << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  const World base = trapdoor(0.0).world();
  {
    World w = base;  // the trapdoor is periodic across y
    w.walls.push_back(make_cylinder("cyl", {0, 0, 0}, {0, 0, 1}, 0.01, 0.02, 1));
    refused(w, "wall 'cyl' is a cylinder in a domain periodic along y");
  }
  {
    World w = base;
    w.domain.periodic = {false, false, false};
    w.walls.push_back(make_cylinder("cyl", {0, 0, 0}, {0, std::sqrt(0.5), std::sqrt(0.5)}, 0.01, 0.02, 1));
    refused(w, "wall 'cyl' has an axis that is not a coordinate axis");
  }
  {
    World w = base;
    w.walls[0].motion = {{0.1, 0, 0}, 0.0, kNever};
    refused(w, "wall 'left' moves");
  }
  {
    World w = base;  // a plate (mesh) whose motion starts later, or ends or is removed within the run
    w.walls[2].motion = {{0, 0, 0.1}, w.time + 1.0, kNever};
    refused(w, "wall 'floor' moves from t = ");
    w.walls[2].motion = {{0, 0, 0.1}, 0.0, w.time + 1e-3};
    refused(w, "wall 'floor' moves until t = ");
    w.walls[2].motion = {};
    w.walls[2].remove_time = w.time + 1e-3;
    refused(w, "wall 'floor' is removed at t = ");
  }
  {
    World w = base;
    w.walls[1].normal = {-std::sqrt(0.5), 0, std::sqrt(0.5)};
    refused(w, "wall 'right' is not normal to a coordinate axis");
  }
  {
    World w = base;
    w.sinks[0].lo.x = 0.0;  // half the floor only
    refused(w, "sink 'below' is not a slab at one end of the domain");
  }
  {
    World w = base;
    w.walls[2].half_v = 0.002;  // narrower than the period across y
    refused(w, "wall 'floor' does not span the periodic y extent");
  }
  {
    World w = base;
    w.interactions[0][1].tangential_damping = w.interactions[1][0].tangential_damping = false;
    refused(w, "tangential damping off");
  }
}

// A lifting cylinder: the floor, a 15 mm cylinder 40 mm long standing on it and lifted at 8 mm/s,
// a few grains inside.
Simulation lifting_cylinder() {
  Simulation s = make_sim({0.2, 0.4, 0.3}, 2.5e-6, {0, 0, -9.81});
  Domain d;
  d.lo = {-0.05, -0.05, -0.005};
  d.hi = {0.05, 0.05, 0.1};
  s.set_domain(d);
  s.add_wall(make_plane("floor", {0, 0, 0}, {0, 0, 1}, 0));
  const WallId cyl = s.add_wall(make_cylinder("cylinder", {0, 0, 0}, {0, 0, 1}, 0.015, 0.04, 0));
  std::vector<ParticleSpec> ps;
  for (int i = 0; i < 8; ++i) ps.push_back({{-0.01 + 0.003 * i, 0.001 * i, 0.0012 + 0.0025 * i}, 0.0011, 0, {}, {}});
  s.add_particles(ps);
  s.step();  // fixes the skin
  s.move_wall(cyl, {0, 0, 0.008}, s.world().time, kNever);
  return s;
}

TEST(LiggghtsExport, ALiftedCylinderIsAMovingMeshOnItsRadius) {
  const Simulation s = lifting_cylinder();
  const fs::path dir = fresh_dir("demcal_lx_cylinder");
  io::LiggghtsExportOptions o;
  o.directory = dir.string();
  o.steps = 400;
  const auto sum = io::export_liggghts(s.world(), o);
  EXPECT_EQ(sum.primitive_walls, 1);
  ASSERT_EQ(sum.meshes, 1);
  // 128 facets around, each 2 (15 mm / cos(pi / 128)) sin(pi / 128) = 0.736 mm wide and 40 mm long,
  // 2 triangles each
  EXPECT_EQ(sum.triangles, 128 * 2);
  const auto tris = read_stl(dir / "wall_1.stl");
  ASSERT_EQ(tris.size(), static_cast<std::size_t>(sum.triangles));
  const double R = 0.015 / std::cos(std::acos(-1.0) / 128);
  double zlo = 1, zhi = -1;
  for (const auto& t : tris) {
    for (const Vec3& v : {t.a, t.b, t.c}) {
      EXPECT_NEAR(std::hypot(v.x, v.y), R, 1e-15);  // every corner on the facets' circle
      zlo = std::min(zlo, v.z), zhi = std::max(zhi, v.z);
    }
    const Vec3 m = (1.0 / 3.0) * (t.a + t.b + t.c);  // between the true surface and the corners' circle
    EXPECT_LT(std::hypot(m.x, m.y), R);
    EXPECT_GE(std::hypot(m.x, m.y), 0.015 * (1 - 1e-12));
  }
  EXPECT_NEAR(zlo, s.world().walls[1].point.z, 1e-15);
  EXPECT_NEAR(zhi - zlo, 0.04, 1e-15);
  // the side's area: 128 facets of width 2 R sin(pi / 128), 40 mm tall
  EXPECT_NEAR(area(tris), 128 * 2 * R * std::sin(std::acos(-1.0) / 128) * 0.04, 1e-12);
  const std::string deck = slurp(dir / "in.demcal");
  const auto mesh = deck.find("fix meshwalls all wall/gran"),
             move = deck.find("fix move_m1 all move/mesh mesh m1 linear 0 0 0.008\n");
  ASSERT_NE(move, std::string::npos) << deck;
  EXPECT_LT(mesh, move) << "the motion follows the wall fix";
  // a run that would carry the cylinder's top out of the box (10 cm) is refused
  o.steps = 30000000;  // 75 s at 8 mm/s
  try {
    io::export_liggghts(s.world(), o);
    ADD_FAILURE() << "exported a cylinder that leaves the box";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wall 'cylinder' leaves the box during the deck's run"), std::string::npos)
        << e.what();
  }
}

// Runs the exported deck where LIGGGHTS is installed (bench/liggghts_on_cases.sh installs it).
TEST(LiggghtsExport, LiggghtsRunsTheDeck) {
  if (std::system("command -v liggghts > /dev/null 2>&1") != 0) GTEST_SKIP() << "liggghts is not installed";
  const Simulation s = trapdoor(0.0);
  const fs::path dir = export_open_trapdoor(s, "demcal_lx_run", 200, 100, 2);
  const std::string cmd = "cd '" + dir.string() + "' && liggghts -in in.demcal -log log.lammps > out.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "out.txt");
  const std::string log = slurp(dir / "log.lammps");
  EXPECT_NE(log.find("DEMCAL_EXPORT done"), std::string::npos) << log;
  EXPECT_NE(log.find("for 100 steps with 20 atoms"), std::string::npos) << log;
}

// The lifted cylinder's deck runs in LIGGGHTS, the mesh moving.
TEST(LiggghtsExport, LiggghtsRunsTheLiftedCylinder) {
  if (std::system("command -v liggghts > /dev/null 2>&1") != 0) GTEST_SKIP() << "liggghts is not installed";
  const Simulation s = lifting_cylinder();
  const fs::path dir = fresh_dir("demcal_lx_lift");
  io::LiggghtsExportOptions o;
  o.directory = dir.string();
  o.steps = 200;
  o.chunk = 100;
  io::export_liggghts(s.world(), o);
  const std::string cmd = "cd '" + dir.string() + "' && liggghts -in in.demcal -log log.lammps > out.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "out.txt");
  const std::string log = slurp(dir / "log.lammps");
  EXPECT_NE(log.find("DEMCAL_EXPORT done"), std::string::npos) << log;
  EXPECT_NE(log.find("for 100 steps with 8 atoms"), std::string::npos) << log;
}
