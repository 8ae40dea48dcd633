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

void check_study_method(const std::string& method) {
  for (const char* m : {"auto", "calibrate", "sweep", "sensitivity", "scaling", "run"})
    if (method == m) return;
  throw InputError("study method '" + method + "' (known: auto, calibrate, sweep, sensitivity, scaling, run)");
}

StudyRun run_study(const StudyRequest& r) {
  check_study_method(r.method);
  StudyRun run{r.method == "auto" ? study_method(r.config) : r.method, 0};
  if (run.method == "run") {
    run.status = run_file({.config = r.config, .out_dir = r.out_dir, .resume = r.resume, .quiet = r.quiet});
  } else if (run.method == "scaling") {
    run.status = run_scaling({.config = r.config, .out_dir = r.out_dir, .quiet = r.quiet});
  } else {  // calibrate, sweep or sensitivity (check_study_method refused anything else)
    const StudyOptions o{.config = r.config, .out_dir = r.out_dir, .resume = r.resume, .quiet = r.quiet};
    run.status = run.method == "sweep"         ? run_sweep(o)
                 : run.method == "sensitivity" ? run_sensitivity(o)
                                               : run_calibrate(o);
  }
  return run;
}

}  // namespace demcal::engine
