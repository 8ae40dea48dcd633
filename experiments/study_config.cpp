#include "experiments/study_config.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "io/toml_reader.hpp"
#include "objectives/registry.hpp"

namespace demcal::experiments {

namespace {

std::string field_names() {
  std::string s;
  for (const auto& [n, m] : spec_fields()) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

double LiftingCylinderSpec::*find_field(const std::string& name) {
  for (const auto& [n, m] : spec_fields())
    if (name == n) return m;
  throw InputError("'" + name + "' is not a lifting-cylinder input (known: " + field_names() + ")");
}

// A [test] field name given under `key` of r's table: reported there if it is not one.
void require_field(io::Reader& r, const std::string& key, const std::string& name) {
  try {
    find_field(name);
  } catch (const InputError& e) {
    r.fail(key, e.what());
  }
}

std::map<std::string, double> read_set(io::Reader& r, const std::string& key) {
  std::map<std::string, double> out;
  const toml::table* t = r.table(key);
  if (!t) return out;
  io::Reader s(*t, r.where() + "." + key);
  for (const auto& [k, v] : *t) {
    const std::string name(k.str());
    require_field(s, name, name);
    out[name] = s.number(name);
  }
  s.finish();
  return out;
}

}  // namespace

void set_test_field(LiftingCylinderSpec& spec, const std::string& name, double value) {
  spec.*find_field(name) = value;
}

double get_test_field(const LiftingCylinderSpec& spec, const std::string& name) { return spec.*find_field(name); }

SensitivitySettings parse_sensitivity(const toml::table& t, const std::string& where,
                                      const std::vector<std::string>& responses, const FieldCheck& check_name) {
  io::Reader r(t, where);
  SensitivitySettings z;
  z.present = true;
  const std::vector<std::string> methods =
      r.has("methods") ? r.strings("methods", 0) : std::vector<std::string>{"morris"};
  if (methods.empty()) r.fail("methods", "name at least one method (\"morris\", \"sobol\")");
  for (const auto& m : methods) {
    if (m == "morris")
      z.morris = true;
    else if (m == "sobol")
      z.sobol = true;
    else
      r.fail("methods", "'" + m + "' is not a method (expected \"morris\" and/or \"sobol\")");
  }
  std::string known;
  for (const auto& x : responses) known += (known.empty() ? "\"" : ", \"") + x + "\"";
  z.response = r.string("response", responses.front());
  if (std::find(responses.begin(), responses.end(), z.response) == responses.end())
    r.fail("response", "'" + z.response + "' is not measured by this test (expected " + known + ")");
  z.trajectories = static_cast<int>(r.integer("trajectories", 6, 2, 100000));
  z.levels = static_cast<int>(r.integer("levels", 4, 2, 1000));
  if (z.levels % 2) r.fail("levels", "must be even (the Morris step is levels / (2 (levels - 1)) of the range)");
  z.samples = static_cast<std::size_t>(r.integer("samples", 0, 0, 10000000));
  if (z.sobol && z.samples < 2) r.fail("samples", "\"sobol\" needs samples = N >= 2 (it costs N (k + 2) runs)");
  z.design_seed = static_cast<std::uint64_t>(r.integer("design_seed", 1, 0, 4294967295LL));
  z.bootstrap = static_cast<int>(r.integer("bootstrap", 1000, 0, 1000000));
  z.confidence = r.number("confidence", 0.95, 0.5, 0.999);
  z.surrogate = r.boolean("surrogate", true);
  z.parallel_runs = static_cast<int>(r.integer("parallel_runs", 0, 0, 1024));
  z.threads_per_run = static_cast<int>(r.integer("threads_per_run", 1, 1, 1024));
  if (const toml::table* st = r.table("set")) {
    io::Reader sr(*st, where + ".set");
    for (const auto& [k, v] : *st) {
      const std::string name(k.str());
      check_name(sr, name, name);
      z.set[name] = sr.number(name);
    }
    sr.finish();
  }
  int k = 0;
  for (const toml::table* a : io::array_of_tables(r, t, "parameter")) {
    io::Reader pr(*a, where + " [[parameter]] #" + std::to_string(++k));
    calib::SensitivityParameter p;
    p.name = pr.string("name");
    check_name(pr, "name", p.name);
    for (const auto& q : z.parameters)
      if (q.name == p.name) pr.fail("name", "parameter '" + p.name + "' is given twice");
    if (z.set.count(p.name)) pr.fail("name", "'" + p.name + "' is also in set");
    p.lo = pr.number("lo");
    p.hi = pr.number("hi");
    if (!(p.lo < p.hi)) pr.fail("hi", "must be greater than lo (" + std::to_string(p.lo) + ")");
    p.log = pr.boolean("log", false);
    if (p.log && !(p.lo > 0)) pr.fail("log", "a log-scaled parameter needs lo > 0");
    pr.finish();
    z.parameters.push_back(p);
  }
  if (z.parameters.empty()) r.fail("parameter", "name at least one [[sensitivity.parameter]]");
  if (z.sobol && 2 * z.parameters.size() > 40) r.fail("parameter", "Sobol indices take at most 20 parameters");
  r.finish();
  return z;
}

StudyConfig load_study_text(const std::string& text, const std::string& source) {
  toml::table root = io::parse_toml(text, source);
  StudyConfig c;
  c.source = source;
  c.text = text;
  io::Reader top(root, source);

  if (const toml::table* t = top.table("test")) {
    io::Reader r(*t, source + " [test]");
    for (const auto& [k, v] : *t) {
      const std::string name(k.str());
      if (name == "contact_model") {  // the law, by name (the one input that is not a number)
        c.test.contact_model = r.string(name);
        try {
          find_contact_model(c.test.contact_model);
        } catch (const InputError& e) {
          r.fail(name, e.what());
        }
        continue;
      }
      require_field(r, name, name);
      set_test_field(c.test, name, r.number(name));
    }
    // the law must run with what the test gives (e.g. hooke_history needs springs it has not)
    try {
      find_contact_model(c.test.contact_model)
          .check({.restitution = c.test.restitution,
                  .friction = c.test.friction,
                  .rolling_friction = c.test.rolling_friction},
                 "contact model " + c.test.contact_model);
    } catch (const InputError& e) {
      r.fail("contact_model", std::string(e.what()) + " (the lifting-cylinder test gives no spring stiffness)");
    }
    r.finish();
  }

  if (const toml::table* t = top.table("evaluation")) {
    io::Reader r(*t, source + " [evaluation]");
    if (r.has("seeds")) {
      c.seeds.clear();
      for (long long s : r.integers("seeds", 0, std::numeric_limits<long long>::max())) {
        c.seeds.push_back(static_cast<std::uint64_t>(s));
      }
      if (c.seeds.empty()) r.fail("seeds", "list at least one seed");
      if (std::set<std::uint64_t>(c.seeds.begin(), c.seeds.end()).size() != c.seeds.size())
        r.fail("seeds", "seeds must differ (each is one random packing)");
    }
    c.estimator = r.string("estimator", c.estimator);
    if (c.estimator != "silhouette" && c.estimator != "profile" && c.estimator != "cone")
      r.fail("estimator", "'" + c.estimator + "' is not an estimator (expected silhouette, profile or cone)");
    c.threads_per_run = static_cast<int>(r.integer("threads_per_run", 1, 1, 1024));
    c.parallel_runs = static_cast<int>(r.integer("parallel_runs", 0, 0, 1024));
    c.reuse_packings = r.boolean("reuse_packings", true);
    r.finish();
  }

  double single_target = 29.0;
  bool has_single_target = false;
  if (const toml::table* t = top.table("calibration")) {
    io::Reader r(*t, source + " [calibration]");
    c.objective = r.string("objective", c.objective);
    try {
      objectives::find_objective(c.objective);
    } catch (const InputError& e) {
      r.fail("objective", e.what());
    }
    if (c.objective != "angle_of_repose")
      r.fail("objective",
             "'" + c.objective +
                 "' is not measured by the lifting-cylinder test; a lifting-cylinder "
                 "study fits angle_of_repose (piv_field needs the sinkhole test, which demcal calibrate does "
                 "not run yet)");
    c.optimiser.algorithm = r.string("algorithm", "cobyla");
    c.optimiser.max_evaluations = static_cast<int>(r.integer("max_evaluations", 12, 1, 100000));
    c.tolerance_deg = r.number("tolerance_deg", 0.5, 0.0, 90.0);
    c.optimiser.xtol_abs = r.number("xtol", 0.01, 0.0);
    c.optimiser.initial_step = r.number("initial_step", 0.0, 0.0);
    c.optimiser.stop_on_failure = r.boolean("stop_on_failure", false);
    c.optimiser.failure_penalty = r.number("failure_penalty", 1e4, 0.0);
    has_single_target = r.has("target_aor");
    single_target = r.number("target_aor", 29.0, 0.0, 90.0);
    if (!(single_target > 0 && single_target < 90)) r.fail("target_aor", "must be strictly between 0 and 90 deg");
    r.finish();
  }

  int k = 0;
  for (const toml::table* t : io::array_of_tables(top, root, "parameter")) {
    io::Reader r(*t, source + " [[parameter]] #" + std::to_string(++k));
    calib::Parameter p;
    p.name = r.string("name");
    require_field(r, "name", p.name);
    for (const auto& q : c.parameters)
      if (q.name == p.name) r.fail("name", "parameter '" + p.name + "' is given twice");
    p.lo = r.number("lo");
    p.hi = r.number("hi");
    if (!(p.lo < p.hi)) r.fail("hi", "must be greater than lo (" + std::to_string(p.lo) + ")");
    p.initial = r.number("initial", 0.5 * (p.lo + p.hi), p.lo, p.hi);
    r.finish();
    c.parameters.push_back(p);
  }

  k = 0;
  for (const toml::table* t : io::array_of_tables(top, root, "stage")) {
    io::Reader r(*t, source + " [[stage]] #" + std::to_string(++k));
    StudyStage s;
    s.name = r.string("name", "stage" + std::to_string(k));
    s.target_aor = r.number("target_aor", {}, 0.0, 90.0);
    if (!(s.target_aor > 0 && s.target_aor < 90)) r.fail("target_aor", "must be strictly between 0 and 90 deg");
    s.fit = r.strings("fit", 0);
    if (s.fit.empty()) r.fail("fit", "name at least one [[parameter]] to fit");
    for (const auto& f : s.fit) {
      bool known = false;
      for (const auto& p : c.parameters) known |= p.name == f;
      if (!known) r.fail("fit", "'" + f + "' is not one of the [[parameter]] tables");
    }
    s.set = read_set(r, "set");
    for (const auto& f : s.fit)
      if (s.set.count(f)) r.fail("set", "'" + f + "' is both fitted and set by this stage");
    r.finish();
    c.stages.push_back(s);
  }
  if (c.stages.empty() && !c.parameters.empty()) {
    StudyStage s;
    s.name = "fit";
    s.target_aor = single_target;
    for (const auto& p : c.parameters) s.fit.push_back(p.name);
    c.stages.push_back(s);
  } else if (!c.stages.empty() && has_single_target) {
    top.fail("calibration", "target_aor is given both in [calibration] and in [[stage]]; keep one");
  }

  if (const toml::table* t = top.table("sweep")) {
    io::Reader r(*t, source + " [sweep]");
    c.sweep_set = read_set(r, "set");
    k = 0;
    for (const toml::table* a : io::array_of_tables(r, *t, "axis")) {
      io::Reader ar(*a, source + " [[sweep.axis]] #" + std::to_string(++k));
      SweepAxis ax;
      ax.parameter = ar.string("parameter");
      require_field(ar, "parameter", ax.parameter);
      ax.values = ar.numbers("values");
      if (ax.values.empty()) ar.fail("values", "list at least one value");
      ar.finish();
      c.sweep_axes.push_back(ax);
    }
    if (c.sweep_axes.empty()) r.fail("axis", "a sweep needs at least one [[sweep.axis]]");
    double points = 1;
    for (const auto& ax : c.sweep_axes) points *= static_cast<double>(ax.values.size());
    if (points > 1e6)
      r.fail("axis", "the grid has " + io::num(points) +
                         " points (the product of the axes' lengths), more than the "
                         "1,000,000 a sweep may hold; sweep fewer values, or split it");
    r.finish();
  }

  if (const toml::table* t = top.table("sensitivity"))
    c.sensitivity = parse_sensitivity(
        *t, source + " [sensitivity]", {"aor"},
        [](io::Reader& r, const std::string& key, const std::string& name) { require_field(r, key, name); });

  if (const toml::table* t = top.table("output")) {
    io::Reader r(*t, source + " [output]");
    c.output_dir = r.string("directory", c.output_dir);
    r.finish();
  }
  top.finish();
  return c;
}

StudyConfig load_study_file(const std::string& path) { return load_study_text(io::read_config_file(path), path); }

}  // namespace demcal::experiments
