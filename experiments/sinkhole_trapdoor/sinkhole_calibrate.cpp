// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal calibrate <sinkhole case with [calibrate]>`: fit drainage parameters to measured
// displacement fields (objectives/piv_field). See sinkhole_case.hpp for the schema.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "experiments/sinkhole_trapdoor/sinkhole_case.hpp"
#include "io/checkpoint.hpp"
#include "io/piv_import.hpp"
#include "objectives/piv_field.hpp"
#include "version.hpp"

namespace demcal::experiments {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

PivMisfitModel::PivMisfitModel(const SinkholeCase& c, int threads) : k_(c.calibrate), base_(c.spec) {
  if (!k_.present) throw InputError(c.source + ": no [calibrate] table (the measured fields and the packing to drain)");
  if (threads > 0) base_.threads = threads;
  for (const std::string& path : k_.measured) {
    io::PivImportSpec is;
    is.path = path, is.x = k_.x, is.y = k_.y, is.u = k_.u, is.v = k_.v, is.valid = k_.valid, is.units = k_.units;
    is.y_down = k_.y_down;
    measured_.push_back(io::import_piv_field(is));
  }
  objectives::PivFieldSettings ps;
  ps.both_components = k_.both_components;
  objective_ = std::make_shared<objectives::PivFieldObjective>(measured_, ps);
  for (double t : k_.times) t_max_ = std::max(t_max_, t);
  if (!fs::exists(k_.packing))
    throw InputError(c.source + ", [calibrate] packing: no file '" + k_.packing + "' (make it with `demcal run`)");
  packing_ = std::make_shared<const World>(io::read_checkpoint(k_.packing));
  window_ = k_.window > 0 ? k_.window : base_.subset;
}

calib::Evaluation PivMisfitModel::operator()(const std::vector<std::string>& names,
                                             const std::vector<double>& x) const {
  SinkholeSpec s = base_;
  for (std::size_t i = 0; i < x.size(); ++i) set_spec_field(s, names[i], x[i]);
  s.max_drain_time = t_max_ + 1.5 * s.observe_interval;
  s.stop_after_tc = 0.0;
  std::vector<measure::DisplacementGrid> sim(measured_.size());
  std::vector<char> done(measured_.size(), 0);
  DrainOptions d;
  d.on_observe = [&](const World& w, const SinkholeSample& p) {
    for (std::size_t m = 0; m < k_.times.size(); ++m) {
      if (done[m] || p.t < k_.times[m] - 0.5 * s.observe_interval) continue;
      sim[m] = measured_[m];
      measure::gather_particle_displacements(sim[m], w.particles.x_origin, w.particles.x, {}, window_);
      done[m] = 1;
    }
  };
  const auto t0 = Clock::now();
  run_drainage(s, *packing_, d);
  for (std::size_t m = 0; m < done.size(); ++m)
    if (!done[m]) throw SimulationError("the drainage ended before t = " + std::to_string(k_.times[m]) + " s", 0);
  const objectives::PivFieldMisfit mf = (*objective_)(sim);
  calib::Evaluation e;
  e.x = x;
  e.seeds = {s.seed};
  e.values = mf.stage_errors;
  e.objective = mf.misfit;
  e.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return e;
}

}  // namespace demcal::experiments
