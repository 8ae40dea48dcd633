// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/study_config.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "contact/registry.hpp"
#include "core/error.hpp"
#include "io/field_reader.hpp"
#include "io/optimiser_reader.hpp"
#include "io/realisations_reader.hpp"
#include "piv/pile_photo.hpp"
#include "io/toml_reader.hpp"
#include "objectives/registry.hpp"

namespace demcal::engine {

using namespace demcal::experiments;  // the experiments this reader and runner serve

namespace {

const std::string& kWhat = lifting_cylinder_fields().unknown_phrase();

const FieldSchema& schema() {
  static const FieldSchema s = lifting_cylinder_fields().schema();
  return s;
}

std::string relative_to(const std::string& source, const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::path(path).is_absolute()) return path;
  return (fs::path(source).parent_path() / path).lexically_normal().string();
}

// [photo]: how to read the lab's side photograph of the pile (piv/pile_photo.hpp); measures it and
// returns the target angle (its standard error goes to target_standard_error unless that is given).
double read_photo_target(io::Reader& top, const toml::table& root, StudyConfig& c) {
  const toml::table* t = top.table("photo");
  if (!t) top.fail("photo", "target_photo needs a [photo] table (scale, floor_line)");
  io::Reader r(*t, c.source + " [photo]");
  piv::PilePhotoSpec s;
  s.path = c.target_photo;
  s.m_per_px = r.number("m_per_px", 0.0, 0.0, 1.0);
  if (r.has("scale_points")) s.scale_points = r.numbers("scale_points", 4);
  s.scale_distance = r.number("scale_distance", 0.0, 0.0, 100.0);
  if (r.has("floor_line")) s.floor_line = r.numbers("floor_line", 4);
  s.dark_pile = r.boolean("dark_pile", true);
  s.grain_diameter = r.number("grain_diameter", 0.5 * (c.test.d_min + c.test.d_max), 1e-6, 1.0);
  s.band_lo = r.number("band_lo", 0.2, 0.0, 1.0);
  s.band_hi = r.number("band_hi", 0.8, 0.0, 1.0);
  r.finish();
  (void)root;
  const piv::PilePhotoAngle a = piv::measure_pile_photo(s);
  if (!c.target_standard_error_given) c.target_standard_error = a.standard_error;
  char b[320];
  std::snprintf(b, sizeof b,
                "target from the photo %s: %.2f deg (left flank %.2f, right %.2f; standard error %.2f deg), pile "
                "%.1f mm high, floor tilted %.2f deg in the image",
                s.path.c_str(), a.mean_deg, a.left_deg, a.right_deg, a.standard_error, a.pile_height_m * 1e3,
                a.tilt_deg);
  c.target_note = b;
  return a.mean_deg;
}

}  // namespace

void set_test_field(LiftingCylinderSpec& spec, const std::string& name, double value) {
  lifting_cylinder_fields().set(spec, name, value);
}

double get_test_field(const LiftingCylinderSpec& spec, const std::string& name) {
  return lifting_cylinder_fields().get(spec, name);
}

namespace {

// methods = ["morris", "sobol"] (default morris), or none where points = "..." lists the design.
void read_sensitivity_methods(io::Reader& r, SensitivitySettings& z) {
  const bool listed = r.has("points");
  if (listed && r.has("methods"))
    r.fail("methods",
           "points = \"...\" replaces the Morris and Saltelli designs (its analysis is the quadratic "
           "response surface); give either points or methods");
  const std::vector<std::string> methods = listed             ? std::vector<std::string>{}
                                           : r.has("methods") ? r.strings("methods", 0)
                                                              : std::vector<std::string>{"morris"};
  if (!listed && methods.empty()) r.fail("methods", "name at least one method (\"morris\", \"sobol\")");
  for (const auto& m : methods) {
    if (m == "morris")
      z.morris = true;
    else if (m == "sobol")
      z.sobol = true;
    else
      r.fail("methods", "'" + m + "' is not a method (expected \"morris\" and/or \"sobol\")");
  }
}

// points = "file.csv": the listed design, one column per [[sensitivity.parameter]], each point
// within its ranges, enough of them for the quadratic surface and its leave-one-out error.
void read_listed_points(io::Reader& r, const std::string& source, const FieldSchema& fields, const std::string& what,
                        SensitivitySettings& z) {
  z.points_file = relative_to(source, r.string("points"));
  const io::PointList list = io::read_point_list(z.points_file, fields, what);
  const std::size_t k = z.parameters.size();
  std::vector<std::size_t> column(k);
  for (std::size_t j = 0; j < k; ++j) {
    const auto at = std::find(list.names.begin(), list.names.end(), z.parameters[j].name);
    if (at == list.names.end())
      r.fail("points", "'" + z.points_file + "' has no column '" + z.parameters[j].name +
                           "' (each [[sensitivity.parameter]] needs one)");
    column[j] = static_cast<std::size_t>(at - list.names.begin());
  }
  if (list.names.size() != k)
    r.fail("points", "'" + z.points_file + "' has " + std::to_string(list.names.size()) +
                         " columns; give exactly the " + std::to_string(k) + " [[sensitivity.parameter]] names");
  const std::size_t coefficients = (k + 1) * (k + 2) / 2;
  if (list.points.size() < coefficients + 1)
    r.fail("points", "'" + z.points_file + "' lists " + std::to_string(list.points.size()) +
                         " points; a quadratic surface in " + std::to_string(k) + " parameters has " +
                         std::to_string(coefficients) + " coefficients, so list at least " +
                         std::to_string(coefficients + 1) + " (one more for its leave-one-out error)");
  for (std::size_t i = 0; i < list.points.size(); ++i) {
    std::vector<double> x(k);
    for (std::size_t j = 0; j < k; ++j) {
      const auto& p = z.parameters[j];
      x[j] = list.points[i][column[j]];
      if (!(x[j] >= p.lo && x[j] <= p.hi))
        r.fail("points", "'" + z.points_file + "' point " + std::to_string(i + 1) + ": " + p.name + " = " +
                             io::num(x[j]) + " lies outside its [[sensitivity.parameter]] range [" + io::num(p.lo) +
                             ", " + io::num(p.hi) + "]");
    }
    z.points.push_back(x);
  }
}

}  // namespace

SensitivitySettings parse_sensitivity(const toml::table& t, const std::string& source, const std::string& where,
                                      const std::vector<std::string>& responses, const FieldSchema& fields,
                                      const std::string& what) {
  io::Reader r(t, where);
  SensitivitySettings z;
  z.present = true;
  const bool listed = r.has("points");
  read_sensitivity_methods(r, z);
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
  z.set = io::read_set(r, "set", fields, what);
  int k = 0;
  for (const io::ParameterRow& row : io::read_parameter_tables(r, t, "parameter", where + " [[parameter]]", fields,
                                                               what, {.initial = false, .log = true})) {
    if (z.set.count(row.name))
      throw InputError(where + " [[parameter]] #" + std::to_string(k + 1) + ", key 'name': '" + row.name +
                       "' is also in set");
    ++k;
    z.parameters.push_back({row.name, row.lo, row.hi, row.log});
  }
  if (z.parameters.empty()) r.fail("parameter", "name at least one [[sensitivity.parameter]]");
  if (z.sobol && 2 * z.parameters.size() > 40) r.fail("parameter", "Sobol indices take at most 20 parameters");
  const double inputs = static_cast<double>(z.parameters.size());
  const double morris_runs = z.morris ? z.trajectories * (inputs + 1) : 0.0;
  const double sobol_runs = z.sobol ? static_cast<double>(z.samples) * (inputs + 2) : 0.0;
  if (morris_runs + sobol_runs > static_cast<double>(io::kMaxStudyPoints))
    r.fail(z.sobol ? "samples" : "trajectories",
           "the design has " + io::num(morris_runs + sobol_runs) +
               " points (Morris r (k + 1) = " + io::num(morris_runs) + ", Sobol N (k + 2) = " + io::num(sobol_runs) +
               "), more than the " + std::to_string(io::kMaxStudyPoints) + " a study may evaluate");
  if (listed) {
    if (!z.surrogate) r.fail("surrogate", "points = \"...\" is analysed by the quadratic surface; it cannot be off");
    read_listed_points(r, source, fields, what, z);
  }
  r.finish();
  return z;
}

void read_test(const toml::table* t, const std::string& source, StudyConfig& c) {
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
    set_test_field(c.test, name, io::read_field_value(r, name, io::field_named(r, name, name, schema(), kWhat)));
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

// The seeds of a lifting-cylinder study (io/realisations_reader): seeds = [...] or realisations = N
// (seeds 1 ... N); a calibration evaluates every candidate on the same seeds (common random
// numbers), so a precision rule is refused.
std::vector<std::uint64_t> read_fixed_seeds(io::Reader& r, const std::vector<std::uint64_t>& defaults) {
  calib::Realisations d;
  d.seeds = defaults;
  if (r.has("precision"))
    r.fail("precision", "a calibration evaluates every candidate on the same seeds: give seeds or realisations");
  return io::read_realisations(r, d, 1, {}).seeds;
}

void read_evaluation(const toml::table* t, const std::string& source, StudyConfig& c) {
  io::Reader r(*t, source + " [evaluation]");
  c.seeds = read_fixed_seeds(r, c.seeds);
  c.estimator = r.string("estimator", c.estimator);
  if (c.estimator != "silhouette" && c.estimator != "profile" && c.estimator != "cone")
    r.fail("estimator", "'" + c.estimator + "' is not an estimator (expected silhouette, profile or cone)");
  c.threads_per_run = static_cast<int>(r.integer("threads_per_run", 1, 1, 1024));
  c.parallel_runs = static_cast<int>(r.integer("parallel_runs", 0, 0, 1024));
  c.reuse_packings = r.boolean("reuse_packings", true);
  r.finish();
}

// [calibration]; what a later table needs to know: whether an algorithm and a single target were given.
struct CalibrationTarget {
  bool has_algorithm = false;
  double single_target = 29.0;
  bool has_single_target = false;
};

CalibrationTarget read_calibration(const toml::table* t, const std::string& source, StudyConfig& c) {
  CalibrationTarget g;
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
  g.has_algorithm = r.has("algorithm");
  calib::OptimiserSettings defaults = c.optimiser;
  defaults.algorithm = "cobyla", defaults.max_evaluations = 12, defaults.xtol_abs = 0.01, defaults.initial_step = 0.0;
  defaults.stop_on_failure = false, defaults.failure_penalty = 1e4;
  c.optimiser = io::read_optimiser(r, defaults);
  c.tolerance_deg = r.number("tolerance_deg", 0.5, 0.0, 90.0);
  c.final_seeds = static_cast<int>(r.integer("final_seeds", c.final_seeds, 0, 1000));
  c.target_standard_error_given = r.has("target_standard_error");
  c.target_standard_error = r.number("target_standard_error", 0.0, 0.0, 90.0);
  c.lab_realisations =
      static_cast<int>(r.integer("lab_realisations", c.target_standard_error_given ? 0 : 1, 0, 1000000));
  c.confidence = r.number("confidence", 0.95, 0.5, 0.999);
  g.has_single_target = r.has("target_aor");
  g.single_target = r.number("target_aor", 29.0, 0.0, 90.0);
  if (!(g.single_target > 0 && g.single_target < 90)) r.fail("target_aor", "must be strictly between 0 and 90 deg");
  if (r.has("target_photo")) {
    if (g.has_single_target) r.fail("target_photo", "give target_aor or target_photo, not both");
    c.target_photo = relative_to(source, r.string("target_photo"));
    g.has_single_target = true;
  }
  r.finish();
  return g;
}

void read_stages(io::Reader& top, const toml::table& root, const std::string& source, StudyConfig& c) {
  int k = 0;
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
    s.set = io::read_set(r, "set", schema(), kWhat);
    for (const auto& f : s.fit)
      if (s.set.count(f)) r.fail("set", "'" + f + "' is both fitted and set by this stage");
    r.finish();
    c.stages.push_back(s);
  }
}

void read_sweep(const toml::table* t, const std::string& source, StudyConfig& c) {
  io::Reader r(*t, source + " [sweep]");
  c.sweep_set = io::read_set(r, "set", schema(), kWhat);
  if (r.has("points")) {  // an arbitrary list of points instead of a grid
    const std::string file = relative_to(source, r.string("points"));
    if (t->contains("axis")) r.fail("points", "give either points or [[sweep.axis]] tables, not both");
    const io::PointList list = io::read_point_list(file, schema(), kWhat);
    for (std::size_t k = 0; k < list.names.size(); ++k) c.sweep_axes.push_back({list.names[k], {}});
    c.sweep_points = list.points;
    c.sweep_points_file = file;
  }
  int k = 0;
  for (const toml::table* a : io::array_of_tables(r, *t, "axis")) {
    io::Reader ar(*a, source + " [[sweep.axis]] #" + std::to_string(++k));
    SweepAxis ax;
    ax.parameter = ar.string("parameter");
    const FieldInfo& f = io::field_named(ar, "parameter", ax.parameter, schema(), kWhat);
    // issue 30 item 20: a second axis on one parameter won silently, and so did an axis over a value
    // [sweep] set fixes
    for (const SweepAxis& other : c.sweep_axes)
      if (other.parameter == ax.parameter)
        ar.fail("parameter",
                "'" + ax.parameter + "' has an axis already: give each parameter one axis, its values in one list");
    if (c.sweep_set.count(ax.parameter))
      ar.fail("parameter", "'" + ax.parameter + "' is also fixed by [sweep] set: sweep it or set it, not both");
    ax.values = ar.numbers("values");
    if (ax.values.empty()) ar.fail("values", "list at least one value");
    for (double v : ax.values)
      if (!f.contains(v)) ar.fail("values", f.refusal(v));
    ar.finish();
    c.sweep_axes.push_back(ax);
  }
  if (c.sweep_axes.empty()) r.fail("axis", "a sweep needs at least one [[sweep.axis]], or points = \"points.csv\"");
  double points = 1;
  for (const auto& ax : c.sweep_axes) points *= static_cast<double>(ax.values.size());
  if (c.sweep_points.empty() && points > static_cast<double>(io::kMaxStudyPoints))
    r.fail("axis", "the grid has " + io::num(points) +
                       " points (the product of the axes' lengths), more than the "
                       "1,000,000 a sweep may hold; sweep fewer values, or split it");
  r.finish();
}

void read_size_bridge(io::Reader& top, const toml::table* t, const std::string& source, StudyConfig& c) {
  io::Reader r(*t, source + " [size_bridge]");
  SizeBridgeSettings& b = c.size_bridge;
  b.present = true;
  const FieldInfo& d = io::field_named(r, "diameters", "diameter", schema(), kWhat);
  b.diameters = r.numbers("diameters");
  if (b.diameters.empty()) r.fail("diameters", "list at least one cylinder diameter larger than the fit's");
  for (double v : b.diameters) {
    if (!d.contains(v)) r.fail("diameters", d.refusal(v));
    if (!(v > c.test.diameter))
      r.fail("diameters", "each must exceed the fit's cylinder diameter " + io::num(c.test.diameter) + " m (got " +
                              io::num(v) + ")");
  }
  if (!std::is_sorted(b.diameters.begin(), b.diameters.end()) ||
      std::adjacent_find(b.diameters.begin(), b.diameters.end()) != b.diameters.end())
    r.fail("diameters", "list them increasing, each once");
  b.lab_diameter = r.number("lab_diameter", b.lab_diameter);
  if (!d.contains(b.lab_diameter)) r.fail("lab_diameter", d.refusal(b.lab_diameter));
  if (!(b.lab_diameter > c.test.diameter))
    r.fail("lab_diameter", "must exceed the fit's cylinder diameter " + io::num(c.test.diameter) + " m");
  b.seeds = read_fixed_seeds(r, c.seeds);
  b.verify_at_lab_size = r.boolean("verify_at_lab_size", false);
  b.verify_seeds = static_cast<int>(r.integer("verify_seeds", b.verify_seeds, 1, 100));
  b.target_half_width = r.number("target_half_width", 0.0);
  if (!(b.target_half_width >= 0 && b.target_half_width <= 1))
    r.fail("target_half_width", "must be 0 (the sizes run once) to 1, the 95 % half-width in the parameter's units");
  b.max_particle_steps = r.number("max_particle_steps", b.max_particle_steps, 1e6, 1e15);
  if (t->contains("more_diameters")) b.more_diameters = r.numbers("more_diameters");
  for (double v : b.more_diameters) {
    if (!d.contains(v)) r.fail("more_diameters", d.refusal(v));
    if (!(v > c.test.diameter) || v > b.lab_diameter)
      r.fail("more_diameters", "each must exceed the fit's cylinder diameter " + io::num(c.test.diameter) +
                                   " m and be at most the lab's " + io::num(b.lab_diameter) + " m (got " + io::num(v) +
                                   ")");
  }
  r.finish();
  if (c.parameters.size() != 1)
    top.fail("size_bridge",
             "the size bridge corrects one fitted parameter; the study fits " + std::to_string(c.parameters.size()));
}

StudyConfig load_study_text(const std::string& text, const std::string& source) {
  toml::table root = io::parse_toml(text, source);
  StudyConfig c;
  c.source = source;
  c.text = text;
  io::Reader top(root, source);

  if (const toml::table* t = top.table("test")) read_test(t, source, c);
  if (const toml::table* t = top.table("evaluation")) read_evaluation(t, source, c);

  CalibrationTarget g;
  if (const toml::table* t = top.table("calibration")) g = read_calibration(t, source, c);

  for (const io::ParameterRow& row :
       io::read_parameter_tables(top, root, "parameter", source + " [[parameter]]", schema(), kWhat))
    c.parameters.push_back({row.name, row.lo, row.hi, row.initial});

  read_stages(top, root, source, c);
  if (!c.target_photo.empty()) {
    g.single_target = read_photo_target(top, root, c);
    if (!c.stages.empty()) top.fail("calibration", "target_photo fits a single stage; remove the [[stage]] tables");
  } else if (top.has("photo")) {
    top.fail("photo", "a [photo] table needs [calibration] target_photo");
  }
  if (c.stages.empty() && !c.parameters.empty()) {
    StudyStage s;
    s.name = "fit";
    s.target_aor = g.single_target;
    for (const auto& p : c.parameters) s.fit.push_back(p.name);
    c.stages.push_back(s);
  } else if (!c.stages.empty() && g.has_single_target) {
    top.fail("calibration", "target_aor is given both in [calibration] and in [[stage]]; keep one");
  }

  // without an algorithm named: the bracketing secant where every stage fits one parameter (a
  // monotone root in one unknown), COBYLA otherwise
  if (!g.has_algorithm && !c.stages.empty() &&
      std::all_of(c.stages.begin(), c.stages.end(), [](const StudyStage& s) { return s.fit.size() == 1; }))
    c.optimiser.algorithm = "secant";

  if (const toml::table* t = top.table("sweep")) read_sweep(t, source, c);

  if (const toml::table* t = top.table("size_bridge")) read_size_bridge(top, t, source, c);

  if (const toml::table* t = top.table("sensitivity"))
    c.sensitivity = parse_sensitivity(*t, source, source + " [sensitivity]", {"aor"}, schema(), kWhat);

  if (const toml::table* t = top.table("output")) {
    io::Reader r(*t, source + " [output]");
    c.output_dir = r.string("directory", c.output_dir);
    r.finish();
  }
  top.finish();
  return c;
}

StudyConfig load_study_file(const std::string& path) { return load_study_text(io::read_config_file(path), path); }

std::vector<std::uint64_t> final_seed_list(const StudyConfig& c) {
  std::vector<std::uint64_t> s = c.seeds;
  std::uint64_t next = s.empty() ? 1 : *std::max_element(s.begin(), s.end()) + 1;
  while (static_cast<int>(s.size()) < c.final_seeds) s.push_back(next++);
  return s;
}

std::vector<std::uint64_t> more_seeds(const StudyConfig& c, const std::vector<std::uint64_t>& used, std::size_t count) {
  std::vector<std::uint64_t> out, taken = used;
  const std::vector<std::uint64_t> finals = final_seed_list(c);
  for (std::uint64_t s : finals)
    if (out.size() < count && std::find(taken.begin(), taken.end(), s) == taken.end())
      out.push_back(s), taken.push_back(s);
  std::uint64_t next = 1;
  for (std::uint64_t s : taken) next = std::max(next, s + 1);
  for (std::uint64_t s : finals) next = std::max(next, s + 1);
  while (out.size() < count) out.push_back(next++);
  return out;
}

}  // namespace demcal::engine
