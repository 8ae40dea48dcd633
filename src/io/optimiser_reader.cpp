// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/optimiser_reader.hpp"

#include <algorithm>

namespace demcal::io {

calib::OptimiserSettings read_optimiser(Reader& r, calib::OptimiserSettings o, const OptimiserKeys& keys) {
  o.algorithm = r.string("algorithm", o.algorithm);
  if (!o.algorithm.empty() && std::find(keys.also.begin(), keys.also.end(), o.algorithm) == keys.also.end()) {
    try {
      calib::check_algorithm(o.algorithm);
    } catch (const InputError& e) {
      std::string also;
      for (const auto& a : keys.also) also += ", " + a;
      r.fail("algorithm", std::string(e.what()) + (also.empty() ? "" : " (or" + also.substr(1) + ")"));
    }
  }
  o.max_evaluations = static_cast<int>(r.integer("max_evaluations", o.max_evaluations, 1, 100000));
  o.xtol_abs = r.number("xtol", o.xtol_abs, 0.0);
  o.initial_step = r.number("initial_step", o.initial_step, 0.0);
  if (keys.penalty) {
    o.failure_penalty = r.number("failure_penalty", o.failure_penalty, 0.0);
    o.stop_on_failure = r.boolean("stop_on_failure", o.stop_on_failure);
  }
  return o;
}

}  // namespace demcal::io
