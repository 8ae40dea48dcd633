// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/runner.hpp"

#include "core/error.hpp"
#include "io/toml_reader.hpp"

namespace demcal::engine {

std::string study_method(const std::string& config_path) {
  const toml::table t = io::parse_toml(io::read_config_file(config_path), config_path);
  if (t.contains("scaling")) return "scaling";
  if (t.contains("sinkhole")) return "run";
  const bool calibration = t.contains("calibration") || t.contains("objective") || t.contains("stage");
  if (t.contains("sweep") && !calibration) return "sweep";
  if (t.contains("sensitivity") && !calibration) return "sensitivity";
  return "calibrate";
}

StudyRun run_study(const StudyRequest& r) {
  StudyRun run{r.method == "auto" ? study_method(r.config) : r.method, 0};
  if (run.method == "run") {
    run.status = run_file({.config = r.config, .out_dir = r.out_dir, .resume = r.resume, .quiet = r.quiet});
  } else if (run.method == "scaling") {
    run.status = run_scaling({.config = r.config, .out_dir = r.out_dir, .quiet = r.quiet});
  } else if (run.method == "calibrate" || run.method == "sweep" || run.method == "sensitivity") {
    const StudyOptions o{.config = r.config, .out_dir = r.out_dir, .resume = r.resume, .quiet = r.quiet};
    run.status = run.method == "sweep"         ? run_sweep(o)
                 : run.method == "sensitivity" ? run_sensitivity(o)
                                               : run_calibrate(o);
  } else {
    throw InputError("study method '" + r.method + "' (known: auto, calibrate, sweep, sensitivity, scaling, run)");
  }
  return run;
}

}  // namespace demcal::engine
