// SPDX-License-Identifier: GPL-3.0-or-later
// PIV on images rendered from a DEM simulation: a small quasi-2D trapdoor (60 x 7.5 mm box, gate
// 12 mm) drains for 40 ms after the gate opens; its front face is rendered at 0.2 mm per pixel
// (piv/render.hpp), the sequence goes through the PIV, and the field is compared with the
// displacements of the front-layer grains (those touching the front wall, what the camera sees)
// gathered on the same grid with a window of one subset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "measure/displacement_grid.hpp"
#include "piv/render.hpp"
#include "piv/scale.hpp"
#include "piv/sequence.hpp"
#include "sim/insertion.hpp"
#include "sim/simulation.hpp"
#include "walls/wall.hpp"

using namespace demcal;

namespace {

struct Snapshot {
  std::map<std::int64_t, Vec3> at;  // id -> centre
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<std::int64_t> id;
};

Snapshot take(const World& w) {
  Snapshot s;
  const auto& p = w.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.at[p.id[i]] = p.x[i];
    s.x.push_back(p.x[i]), s.r.push_back(p.radius[i]), s.id.push_back(p.id[i]);
  }
  return s;
}

}  // namespace

TEST(PivOnDem, RenderedTrapdoorMatchesTheFrontLayerDisplacements) {
  Simulation sim;
  Domain d;
  d.lo = {-0.031, -0.001, -0.03};
  d.hi = {0.031, 0.0085, 0.06};
  sim.set_domain(d);
  Settings st;
  st.threads = 0;
  sim.set_settings(st);
  sim.mutable_world().rng.seed(5);
  const MaterialId sand = sim.add_material({"sand", 3e8, 0.3, 2650});
  const MaterialId acrylic = sim.add_material({"acrylic", 3e8, 0.3, 1190});
  sim.set_interaction(sand, sand, {.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3});
  sim.set_interaction(sand, acrylic, {.restitution = 0.2, .friction = 0.4, .rolling_friction = 0.3});
  for (Wall& w : make_box("sides", {-0.03, 0.0, 0.0}, {0.03, 0.0075, 0.06}, acrylic.index, true, true)) sim.add_wall(w);
  Wall floor = make_plate("floor", {0, 0.00375, 0}, {0, 0, 1}, {1, 0, 0}, 0.03, 0.00375, acrylic.index);
  floor.has_hole = true;
  floor.hole_half_u = 0.006, floor.hole_half_v = 0.00375;
  const WallId gate = sim.add_wall(floor);
  sim.add_sink({"below", {-0.031, -0.001, -0.03}, {0.031, 0.0085, -0.01}});
  InsertSpec in;
  in.material = "sand";
  in.sizes = {0.0024, 0.0036, {}, {}};
  in.region.lo = {-0.03, 0.0, 0.001};
  in.region.hi = {0.03, 0.0075, 0.058};
  in.solid_volume = 5.5e-6;
  insert_particles(sim, in);
  sim.run_for(0.05);
  sim.run_until([](const World& w) { return rms_speed(w) < 5e-3; }, 0.4);

  sim.open_hole_at(gate, sim.world().time);  // open the gate
  std::vector<Snapshot> snaps{take(sim.world())};
  for (int k = 0; k < 4; ++k) {
    sim.run_for(0.01);
    snaps.push_back(take(sim.world()));
  }

  piv::RenderView view;
  view.x0 = -0.03, view.x1 = 0.03, view.z0 = 0.0, view.z1 = 0.04;
  view.px_per_m = 5000;  // 0.2 mm per pixel: grains 12-18 px across
  std::vector<piv::Image> frames;
  for (const auto& s : snaps) frames.push_back(piv::render_front_view(s.x, s.r, s.id, view));
  piv::SequenceSettings ss;
  ss.piv.subset = 41;  // about three grains across
  ss.piv.step = 10;
  ss.piv.roi = {25, 25, 275, 175, {}, {}};
  ss.piv.seed = piv::Point2{40, 40};  // far from the gate, where the soil moves least
  ss.piv.cc_valid = 0.8;
  const piv::SequenceResult r = piv::track_sequence(
      static_cast<int>(frames.size()), [&](int k) { return frames[k]; }, ss);
  const piv::ImageScale scale = piv::view_scale(view);

  // front layer at the gate opening: the grains touching the front wall (y = 0)
  std::vector<char> front;
  std::vector<Vec3> x_ref, x_now;
  for (std::size_t i = 0; i < snaps[0].id.size(); ++i) front.push_back(snaps[0].x[i].y < snaps[0].r[i] + 2e-4);
  const double window = ss.piv.subset / view.px_per_m;
  double top = 0;
  for (std::size_t i = 0; i < snaps[0].x.size(); ++i) top = std::max(top, snaps[0].x[i].z + snaps[0].r[i]);
  int valid_nodes = 0;
  for (std::size_t k = 1; k < snaps.size(); ++k) {
    const measure::DisplacementGrid piv_grid = piv::to_displacement_grid(r.grid, r.frames[k], scale);
    measure::DisplacementGrid dem = piv_grid;
    x_ref.clear(), x_now.clear();
    std::vector<char> inc;
    for (std::size_t i = 0; i < snaps[0].id.size(); ++i) {
      auto it = snaps[k].at.find(snaps[0].id[i]);
      if (it == snaps[k].at.end()) continue;  // gone through the gate
      x_ref.push_back(snaps[0].x[i]), x_now.push_back(it->second), inc.push_back(front[i]);
    }
    measure::gather_particle_displacements(dem, x_ref, x_now, inc, window, 2);
    int nodes = 0, inner_nodes = 0;
    const double nrmse = measure::normalised_rms_difference(piv_grid, dem, &nodes);
    // away from the free surface (a window below the initial top) and from the opening's corners
    measure::DisplacementGrid inner = piv_grid;
    for (int j = 0; j < inner.nz; ++j)
      for (int i = 0; i < inner.nx; ++i) {
        const bool surface = inner.z(j) > top - window;
        const bool corner = std::fabs(std::fabs(inner.x(i)) - 0.006) < window && inner.z(j) < 0.5 * top;
        if (surface || corner) inner.valid[inner.index(i, j)] = 0;
      }
    const double inner_nrmse = measure::normalised_rms_difference(inner, dem, &inner_nodes);

    double max_w = 0;
    for (std::size_t n = 0; n < dem.w.size(); ++n)
      if (dem.valid[n]) max_w = std::max(max_w, std::fabs(dem.w[n]));
    std::printf(
        "t = %.0f ms: PIV valid %d of %zu subsets, %d nodes compared, max settlement %.2f mm, "
        "normalised RMS difference %.3f\n",
        10.0 * k, r.frames[k].valid_count(), r.frames[k].points.size(), nodes, max_w * 1e3, nrmse);
    std::printf("   away from the free surface and the opening's corners: %d nodes, normalised RMS difference %.3f\n",
                inner_nodes, inner_nrmse);
    valid_nodes = nodes;
    EXPECT_GT(nodes, 150) << k;
    // PIV sees the texture of the grains inside a subset (weighted by its contrast), the gathering
    // averages the centres of the front-layer grains in the same window: two spatial filters of a
    // field with steep gradients over the opening and a free surface. Measured 0.07-0.14 overall.
    EXPECT_LT(nrmse, 0.2) << k;
    EXPECT_LT(inner_nrmse, 0.25) << k;
  }
  EXPECT_GT(valid_nodes, 0);

  // The same rendered grains moved by a known smooth field (each grain translated by the field at
  // its centre): the render + PIV chain returns the field within 0.05 px.
  auto field = [](const Vec3& p, double& u, double& w) {
    u = 3.5e-4 + 0.02 * (p.z - 0.015);  // m: translation plus simple shear
    w = -6.0e-4 - 0.01 * p.x;
  };
  Snapshot moved = snaps[0];
  for (auto& p : moved.x) {
    double u, w;
    field(p, u, w);
    p.x += u, p.z += w;
  }
  const piv::Image a = piv::render_front_view(snaps[0].x, snaps[0].r, snaps[0].id, view);
  const piv::Image b = piv::render_front_view(moved.x, moved.r, moved.id, view);
  piv::PivSettings ps = ss.piv;
  ps.roi = {25, 60, 275, 175, {}, {}};  // below the free surface (image rows grow downwards)
  const piv::PivField f = piv::correlate(a, b, piv::make_grid(a.width, a.height, ps), ps);
  double worst = 0, sq = 0;
  int n = 0;
  for (const auto& q : f.subsets) {
    if (!q.valid()) continue;
    const Vec3 at{(q.x - scale.origin_x) * scale.m_per_px, 0, (scale.origin_y - q.y) * scale.m_per_px};
    double u, w;
    field(at, u, w);
    const double eu = q.u - u * view.px_per_m, ev = q.v + w * view.px_per_m;  // image v is down
    worst = std::max({worst, std::fabs(eu), std::fabs(ev)});
    sq += eu * eu + ev * ev, ++n;
  }
  std::printf("known field on rendered grains: %d of %zu subsets valid, RMS error %.4f px, worst %.4f px\n", n,
              f.subsets.size(), std::sqrt(sq / n), worst);
  EXPECT_GT(n, static_cast<int>(0.95 * f.subsets.size()));
  EXPECT_LT(std::sqrt(sq / n), 0.05);
}
