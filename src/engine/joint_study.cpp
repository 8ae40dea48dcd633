// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/joint_study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.hpp"
#include "io/field_reader.hpp"
#include "io/checkpoint.hpp"
#include "sim/simulation.hpp"
#include "io/optimiser_reader.hpp"
#include "io/piv_import.hpp"
#include "io/realisations_reader.hpp"
#include "io/toml_reader.hpp"
#include "objectives/registry.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

// [experiment.<name>]: the inputs through the experiment's field table, then its options.
std::shared_ptr<const experiments::Experiment> read_experiment(io::Reader& parent, const std::string& name,
                                                               const toml::table& t, const std::string& where) {
  std::unique_ptr<experiments::Experiment> e;
  try {
    e = experiments::make_experiment(name);
  } catch (const InputError& err) {
    parent.fail(name, err.what());
  }
  io::Reader r(t, where);
  for (const auto& [input, v] : io::read_fields(r, t, e->inputs())) e->set(input, v);
  for (const std::string& o : e->option_names()) {
    if (!t.contains(o)) continue;
    const toml::node* n = t.get(o);
    const std::string value = n->is_boolean() ? (*n->value<bool>() ? "true" : "false") : r.string(o);
    r.has(o);
    try {
      e->set_option(o, value);
    } catch (const InputError& err) {
      r.fail(o, err.what());
    }
  }
  r.finish();
  e->fix_packing_inputs();
  return e;
}

void read_evaluation(io::Reader& top, JointStudy& s) {
  const toml::table* t = top.table("evaluation");
  if (!t) return;
  io::Reader r(*t, s.source + " [evaluation]");
  if (r.has("precision"))
    r.fail("precision", "a calibration evaluates every candidate on the same seeds: give seeds or realisations");
  calib::Realisations d;
  d.seeds = s.evaluation.seeds;
  s.evaluation.seeds = io::read_realisations(r, d, 1, {}).seeds;
  s.evaluation.threads_per_run = static_cast<int>(r.integer("threads_per_run", 1, 1, 1024));
  s.evaluation.parallel_runs = static_cast<int>(r.integer("parallel_runs", 0, 0, 1024));
  s.reuse_packings = r.boolean("reuse_packings", true);
  r.finish();
}

objectives::PivEnsembleSettings read_piv_target(io::Reader& r, const std::string& source) {
  objectives::PivEnsembleSettings p;
  const fs::path base = fs::path(source).parent_path();
  io::PivImportSpec is;
  is.x = r.string("x", "x_m"), is.y = r.string("y", "z_m"), is.u = r.string("u", "u_m"), is.v = r.string("v", "w_m");
  is.valid = r.string("valid", "valid"), is.units = r.string("units", "m");
  is.y_down = r.boolean("y_down", false);
  p.zncc_weights = r.boolean("zncc_weights", false);  // weight the subsets by the lab PIV's own noise
  if (p.zncc_weights) is.zncc = r.string("zncc", "zncc");
  p.times = r.numbers("times");
  const std::vector<std::string> files = r.strings("measured", 0);
  if (files.size() != p.times.size())
    r.fail("times", std::to_string(p.times.size()) + " times for " + std::to_string(files.size()) + " measured fields");
  for (double t : p.times)
    if (!(t >= 0)) r.fail("times", "times after the gate opened must be >= 0");
  for (const std::string& f : files) {
    is.path = fs::path(f).is_absolute() ? f : (base / f).lexically_normal().string();
    try {
      p.measured.push_back(io::import_piv_field(is));
    } catch (const InputError& err) {
      r.fail("measured", err.what());
    }
  }
  p.both_components = r.boolean("both_components", false);
  p.window = r.number("window", 0.0, 0.0, 1.0);
  // where the information is (objectives/piv_field.hpp): frame and zone weights, the zones' edges
  if (r.has("frame_weights")) p.frame_weights = r.numbers("frame_weights", p.times.size());
  if (r.has("zone_edges")) p.zone_edges = r.numbers("zone_edges", 2);
  if (r.has("zone_weights")) p.zone_weights = r.numbers("zone_weights", 3);
  return p;
}

Term read_objective(const toml::table& t, const std::string& where, const JointStudy& s) {
  io::Reader r(t, where);
  Term term;
  term.kind = r.string("kind");
  term.experiment = r.string("experiment");
  if (!s.experiments.count(term.experiment))
    r.fail("experiment", "'" + term.experiment + "' has no [experiment." + term.experiment + "] table");
  term.weight = r.number("weight", 1.0, 0.0, 1e12);
  objectives::ObjectiveInputs in;
  if (term.kind == "piv_field") {
    in.piv = read_piv_target(r, s.source);
    const experiments::Experiment& ex = *s.experiments.at(term.experiment);
    bool gated = false;
    for (const FieldInfo& f : ex.inputs()) gated |= f.name == "gate_width";
    if (in.piv.zone_edges.empty() && gated) {  // default zones: above the gate, one gate width either side
      const double B = ex.get("gate_width");
      in.piv.zone_edges = {0.5 * B, 1.5 * B};
    }
    if (!in.piv.zone_weights.empty() && in.piv.zone_edges.empty())
      r.fail("zone_weights", "needs zone_edges (this experiment has no gate to place the zones by)");
  } else {
    in.measurement = r.string("measurement", "");
    in.target = r.number("target");
    in.scale = r.number("scale", 1.0, 0.0, 1e12);
  }
  try {
    term.objective = objectives::make_objective(term.kind, in);
  } catch (const InputError& err) {
    r.fail("kind", err.what());
  }
  const auto names = s.experiments.at(term.experiment)->measurement_names();
  const std::string m = term.objective->measurement();
  if (term.kind != "piv_field" && std::find(names.begin(), names.end(), m) == names.end())
    r.fail("measurement", "'" + m + "' is not measured by the " + term.experiment + " test");
  r.finish();
  return term;
}

void read_calibration(io::Reader& top, JointStudy& s) {
  calib::OptimiserSettings& o = s.optimiser;
  o.max_evaluations = 12, o.failure_penalty = 1e4;
  o.algorithm = "";
  const toml::table* t = top.table("calibration");
  if (!t) return;
  io::Reader r(*t, s.source + " [calibration]");
  o.xtol_abs = 1e-3, o.initial_step = 0.0;
  io::OptimiserKeys keys;
  keys.also = {"grid"};  // the engine's own search (grid_fit)
  o = io::read_optimiser(r, o, keys);
  s.grid_points = static_cast<int>(r.integer("grid_points", s.grid_points, 3, 1000));
  s.lab_realisations = static_cast<int>(r.integer("lab_realisations", 1, 0, 1000000));
  r.finish();
}

// A fitted parameter: an input of at least one experiment, within every such one's range.
void read_parameters(io::Reader& top, const toml::table& root, JointStudy& s) {
  FieldSchema all;
  for (const auto& [name, e] : s.experiments)
    for (const FieldInfo& f : e->inputs()) {
      auto it = std::find_if(all.begin(), all.end(), [&](const FieldInfo& g) { return g.name == f.name; });
      if (it == all.end()) {
        all.push_back(f);
      } else {  // the intersection of the ranges
        if (f.lo > it->lo || (f.lo == it->lo && f.lo_open)) it->lo = f.lo, it->lo_open = f.lo_open;
        if (f.hi < it->hi || (f.hi == it->hi && f.hi_open)) it->hi = f.hi, it->hi_open = f.hi_open;
      }
    }
  for (const io::ParameterRow& p : io::read_parameter_tables(top, root, "parameter", s.source + " [[parameter]]", all,
                                                             "'{}' is not an input of the study's experiments"))
    s.parameters.push_back({p.name, p.lo, p.hi, p.initial});
  if (s.parameters.empty()) top.fail("parameter", "name at least one [[parameter]] to fit");
}

}  // namespace

bool is_joint_study(const std::string& text) {
  try {
    return toml::parse(text).contains("objective");
  } catch (const toml::parse_error&) {
    return false;
  }
}

JointStudy load_joint_study(const std::string& text, const std::string& source) {
  const toml::table root = io::parse_toml(text, source);
  JointStudy s;
  s.source = source, s.text = text;
  io::Reader top(root, source);
  if (const toml::table* t = top.table("experiment")) {
    io::Reader er(*t, source + " [experiment]");
    for (const auto& [k, v] : *t) {
      const std::string name(k.str());
      if (!v.is_table()) er.fail(name, "expected a table [experiment." + name + "]");
      er.has(name);
      s.experiments[name] = read_experiment(er, name, *v.as_table(), source + " [experiment." + name + "]");
    }
    er.finish();
  }
  if (s.experiments.empty()) top.fail("experiment", "name at least one [experiment.<name>] table");
  read_evaluation(top, s);
  int k = 0;
  for (const toml::table* t : io::array_of_tables(top, root, "objective"))
    s.terms.push_back(read_objective(*t, source + " [[objective]] #" + std::to_string(++k), s));
  if (s.terms.empty()) top.fail("objective", "name at least one [[objective]]");
  std::set<std::string> framed;
  for (const Term& t : s.terms)
    if (!t.objective->frames().times.empty() && !framed.insert(t.experiment).second)
      top.fail("objective", "two piv_field objectives on the " + t.experiment + " test; give one (with all its times)");
  read_calibration(top, s);
  read_parameters(top, root, s);
  if (s.optimiser.algorithm.empty()) s.optimiser.algorithm = s.parameters.size() == 1 ? "grid" : "bobyqa";
  if (s.optimiser.algorithm == "grid" && s.parameters.size() != 1)
    top.fail("calibration", "algorithm \"grid\" fits one [[parameter]]; " + std::to_string(s.parameters.size()) +
                                " are given (use bobyqa, cobyla, ...)");
  if (const toml::table* t = top.table("output")) {
    io::Reader r(*t, source + " [output]");
    s.output_dir = r.string("directory", s.output_dir);
    if (r.has("known_value")) {
      if (s.parameters.size() != 1)
        r.fail("known_value",
               "marks the value of one [[parameter]]; " + std::to_string(s.parameters.size()) + " are given");
      s.known_value = r.number("known_value", {}, s.parameters[0].lo, s.parameters[0].hi);
    }
    r.finish();
  }
  top.finish();
  return s;
}

JointStudy case_calibration_study(const engine::SinkholeCase& c, int threads,
                                  const std::map<std::string, double>& set) {
  const engine::CalibrateSpec& k = c.calibrate;
  if (!k.present) throw InputError(c.source + ": no [calibrate] table (the measured fields and the packing to drain)");
  if (!fs::exists(k.packing))
    throw InputError(c.source + ", [calibrate] packing: no file '" + k.packing + "' (make it with `demcal run`)");
  JointStudy s;
  s.source = c.source, s.text = c.text, s.output_dir = c.directory;
  experiments::SinkholeSpec spec = c.spec;
  for (const auto& [key, v] : set) engine::set_spec_field(spec, key, v);
  auto ex = std::make_shared<experiments::SinkholeExperiment>(spec);
  ex->set_packing(std::make_shared<const World>(io::read_checkpoint(k.packing)), k.packing);
  s.experiments["sinkhole"] = ex;
  objectives::PivEnsembleSettings p;
  for (const std::string& path : k.measured) {
    io::PivImportSpec is;
    is.path = path, is.x = k.x, is.y = k.y, is.u = k.u, is.v = k.v, is.valid = k.valid, is.units = k.units;
    is.y_down = k.y_down;
    p.measured.push_back(io::import_piv_field(is));
  }
  p.times = k.times, p.both_components = k.both_components, p.window = k.window;
  Term t;
  t.kind = "piv_field", t.experiment = "sinkhole";
  objectives::ObjectiveInputs in;
  in.piv = p;
  t.objective = objectives::make_objective("piv_field", in);
  s.terms.push_back(t);
  s.evaluation.seeds = {c.spec.seed};
  // the case's threads (0: OMP_NUM_THREADS or all cores, as a case run takes them)
  s.evaluation.threads_per_run = bounded_thread_count(threads > 0 ? threads : c.spec.threads);
  s.evaluation.parallel_runs = 1;
  s.reuse_packings = false;  // the packing is the file's
  s.optimiser.algorithm = k.algorithm, s.optimiser.max_evaluations = k.max_evaluations;
  s.optimiser.xtol_abs = k.xtol, s.optimiser.initial_step = k.initial_step;
  s.optimiser.failure_penalty = 1e4;
  s.parameters = k.parameters;
  s.lab_realisations = 0;  // one given packing: no realisations to count
  s.note =
      "every candidate drains the one packing " + k.packing +
      ", so the fit assumes the lab's own grain arrangement (a lab never gives that; for independent packings and an "
      "ensemble misfit with its interval, write the study with [experiment.sinkhole] and a piv_field [[objective]]: "
      "experiments/piv_twin/calibrate_independent.toml)";
  return s;
}

engine::SeedEvaluatorSettings single_test_evaluation(const StudyConfig& c) {
  engine::SeedEvaluatorSettings e;
  e.seeds = c.seeds;
  e.threads_per_run = c.threads_per_run;
  e.parallel_runs = c.parallel_runs;
  e.spread_over_ranks = true;  // every rank runs the search, seed k on rank k % ranks
  return e;
}

JointStudy single_test_study(const StudyConfig& c, const experiments::LiftingCylinderSpec& base, double target_aor) {
  JointStudy s;
  s.source = c.source, s.text = c.text, s.output_dir = c.output_dir;
  s.experiments["lifting_cylinder"] = std::make_shared<experiments::LiftingCylinderExperiment>(base);
  Term t;
  t.kind = "angle_of_repose", t.experiment = "lifting_cylinder";
  objectives::ObjectiveInputs in;
  in.measurement = "aor_" + c.estimator + "_deg", in.target = target_aor;
  t.objective = objectives::make_objective(t.kind, in);
  s.terms.push_back(t);
  s.evaluation = single_test_evaluation(c);
  s.reuse_packings = c.reuse_packings;
  s.optimiser = c.optimiser;
  s.parameters = c.parameters;
  return s;
}

}  // namespace demcal::engine
