// SPDX-License-Identifier: GPL-3.0-or-later
// The Python module `demcal` (pybind11): the experiment protocol (experiments/experiment.hpp) and
// the calibration engine (engine/joint_study.hpp) as functions, and readers of demcal's files.
//
//   experiments()                           the registry: [{name, description}]
//   inputs(name)                            an experiment's inputs: [{name, unit, lo, hi, value, meaning}]
//   run_experiment(name, inputs, seeds=[1], ...) -> [one dict per seed]
//   evaluate_batch(study, points, ...)      -> [one dict per point]; failures returned, not raised
//   read_evaluation_log(path), read_checkpoint(path), read_piv(path)
//
// The GIL is released while simulations run (the seeds and points run side by side on threads);
// progress goes to a callable (called with the GIL held, one dict per report) or, by default, to
// stderr, one line each time a seed enters a stage; each says the seeds (points) done of the total,
// the elapsed time and an ETA. Ctrl-C raises KeyboardInterrupt within about a second (every running
// simulation stops after its step), as does an exception the callable raises. Bad input raises demcal.InputError (a
// ValueError) with the message the CLI prints; a failed simulation in run_experiment raises
// demcal.SimulationError; a file that cannot be written raises demcal.OutputError (an OSError).
// Arrays are numpy arrays: `import demcal` imports numpy first and, in an interpreter without it, raises
// ImportError naming that interpreter and the one setup prepares (/usr/bin/python3 with python3-numpy),
// before any run (it failed after a whole simulation, building the first array).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "calib/batch.hpp"
#include "core/cancel.hpp"
#include "core/dispatch.hpp"
#include "core/error.hpp"
#include "core/stats.hpp"
#include "engine/joint_study.hpp"
#include "engine/evaluator.hpp"
#include "experiments/experiment.hpp"
#include "engine/report.hpp"
#include "engine/runner.hpp"
#include "io/checkpoint.hpp"
#include "io/csv_table.hpp"
#include "io/evaluation_log.hpp"
#include "io/hdf5_file.hpp"
#include "io/toml_reader.hpp"
#include "measure/displacement_grid.hpp"
#include "version.hpp"

namespace py = pybind11;
using namespace demcal;

namespace {

// ---- conversions -------------------------------------------------------------------------------

py::array_t<double> array_of(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  auto m = a.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < v.size(); ++i) m(static_cast<py::ssize_t>(i)) = v[i];
  return a;
}

template <class T>
py::array_t<T> array_of_ints(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  auto m = a.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < v.size(); ++i) m(static_cast<py::ssize_t>(i)) = v[i];
  return a;
}

py::array_t<double> array_of(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.template mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    m(k, 0) = v[i].x, m(k, 1) = v[i].y, m(k, 2) = v[i].z;
  }
  return a;
}

// A node field of a displacement grid as an (nz, nx) array (row j = height z(j)).
template <class T>
py::array_t<double> grid_array(const measure::DisplacementGrid& g, const std::vector<T>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(g.nz), static_cast<py::ssize_t>(g.nx)});
  auto m = a.template mutable_unchecked<2>();
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) m(j, i) = static_cast<double>(v[g.index(i, j)]);
  return a;
}

py::dict grid_dict(const measure::DisplacementGrid& g) {
  std::vector<double> xs(g.nx), zs(g.nz);
  for (int i = 0; i < g.nx; ++i) xs[i] = g.x(i);
  for (int j = 0; j < g.nz; ++j) zs[j] = g.z(j);
  py::dict d;
  d["x"] = array_of(xs), d["z"] = array_of(zs);
  d["u"] = grid_array(g, g.u), d["w"] = grid_array(g, g.w), d["valid"] = grid_array(g, g.valid);
  d["source"] = g.source;
  return d;
}

py::dict world_dict(const World& w) {
  py::dict d;
  d["time"] = w.time, d["step"] = w.step;
  d["contact_model"] = w.contact_model;
  d["id"] = array_of_ints(w.particles.id);
  d["material"] = array_of_ints(w.particles.material);
  d["radius"] = array_of(w.particles.radius);
  d["mass"] = array_of(w.particles.mass);
  d["position"] = array_of(w.particles.x);
  d["velocity"] = array_of(w.particles.v);
  d["angular_velocity"] = array_of(w.particles.omega);
  d["displacement"] = [&] {
    std::vector<Vec3> u(w.particles.size());
    for (std::size_t i = 0; i < u.size(); ++i) u[i] = w.particles.x[i] - w.particles.x_origin[i];
    return array_of(u);
  }();
  py::list mats;
  for (const auto& m : w.materials) mats.append(m.name);
  d["materials"] = mats;
  d["removed"] = py::int_(w.removed.size());
  return d;
}

py::dict measurements_dict(const engine::SeedRun& r) {
  py::dict d;
  d["seed"] = r.seed, d["failed"] = r.failed, d["message"] = r.message, d["notes"] = r.notes;
  d["packing_reused"] = r.packing_reused, d["wall_seconds"] = r.wall_seconds;
  py::dict scalars;
  for (const auto& [k, v] : r.measurements.scalars) scalars[py::str(k)] = v;
  d["scalars"] = scalars;
  py::list frames;
  for (const auto& f : r.measurements.frames) {
    py::dict fd = grid_dict(f.grid);
    fd["t"] = f.t;
    frames.append(fd);
  }
  d["frames"] = frames;
  d["invalid"] = r.measurements.invalid;
  if (!r.failed) d["state"] = world_dict(r.measurements.final_state);
  d["particle_steps"] = r.measurements.particle_steps;
  return d;
}

py::dict evaluation_dict(const Evaluation& e, const std::vector<std::string>& names) {
  py::dict d, x;
  for (std::size_t k = 0; k < names.size() && k < e.x.size(); ++k) x[py::str(names[k])] = e.x[k];
  d["x"] = x;
  d["seeds"] = e.seeds;
  d["values"] = e.values;
  d["objective"] = e.objective;
  d["failed"] = e.failed;
  d["message"] = e.message;
  d["notes"] = e.notes;
  d["wall_seconds"] = e.wall_seconds;
  d["index"] = e.index;
  py::dict m;
  for (const auto& [k, v] : e.measurements) m[py::str(k)] = v;
  d["measurements"] = m;
  const auto noise = e.measurements.find("noise");
  d["noise"] = noise != e.measurements.end() && !noise->second.empty() ? noise->second[0] : NAN;
  return d;
}

// A Python value of a TOML-convertible kind as TOML text (dicts become tables).
void put_toml(toml::table& t, const std::string& key, const py::handle& v, const std::string& where);

toml::array toml_array(const py::handle& seq, const std::string& where) {
  toml::array a;
  for (const py::handle item : seq) {
    if (py::isinstance<py::bool_>(item))
      a.push_back(item.cast<bool>());
    else if (py::isinstance<py::int_>(item))
      a.push_back(item.cast<std::int64_t>());
    else if (py::isinstance<py::float_>(item))
      a.push_back(item.cast<double>());
    else if (py::isinstance<py::str>(item))
      a.push_back(item.cast<std::string>());
    else if (py::isinstance<py::dict>(item)) {
      toml::table sub;
      for (const auto& [k, v] : item.cast<py::dict>()) put_toml(sub, k.cast<std::string>(), v, where);
      a.push_back(std::move(sub));
    } else if (py::isinstance<py::list>(item) || py::isinstance<py::tuple>(item))
      a.push_back(toml_array(item, where));
    else
      throw InputError(where + ": a list holds a " + std::string(py::str(item.get_type())) +
                       " (expected numbers, strings, booleans, lists or dicts)");
  }
  return a;
}

void put_toml(toml::table& t, const std::string& key, const py::handle& v, const std::string& where) {
  const std::string at = where + "." + key;
  if (py::isinstance<py::bool_>(v))
    t.insert_or_assign(key, v.cast<bool>());
  else if (py::isinstance<py::int_>(v))
    t.insert_or_assign(key, v.cast<std::int64_t>());
  else if (py::isinstance<py::float_>(v))
    t.insert_or_assign(key, v.cast<double>());
  else if (py::isinstance<py::str>(v))
    t.insert_or_assign(key, v.cast<std::string>());
  else if (py::isinstance<py::dict>(v)) {
    toml::table sub;
    for (const auto& [k, x] : v.cast<py::dict>()) put_toml(sub, k.cast<std::string>(), x, at);
    t.insert_or_assign(key, std::move(sub));
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v))
    t.insert_or_assign(key, toml_array(v, at));
  else
    throw InputError(at + ": a " + std::string(py::str(v.get_type())) +
                     " cannot be written in a study (expected a number, string, boolean, list or dict)");
}

// A study given as a path, as TOML text or as a dict: its text and where it came from.
std::pair<std::string, std::string> study_text(const py::object& study) {
  if (py::isinstance<py::dict>(study)) {
    toml::table t;
    for (const auto& [k, v] : study.cast<py::dict>()) put_toml(t, k.cast<std::string>(), v, "study");
    std::ostringstream s;
    s << t;
    return {s.str(), "<study dict>"};
  }
  if (py::isinstance<py::str>(study) || py::hasattr(study, "__fspath__")) {
    const std::string s = py::str(py::module_::import("os").attr("fspath")(study));
    if (s.find('\n') != std::string::npos) return {s, "<study text>"};
    return {io::read_config_file(s), s};
  }
  throw InputError("study: expected a file path, TOML text or a dict, not a " + std::string(py::str(study.get_type())));
}

// ---- progress ----------------------------------------------------------------------------------

// Reports from worker threads: to the Python callable (GIL taken) or to stderr on each stage
// change, with the runs (seeds or points) done of the total, the elapsed time and an ETA from the
// mean time of a finished run. run() does the work in a thread of its own and, every 0.1 s, takes
// the GIL to check the interpreter's signals: Ctrl-C (KeyboardInterrupt), like an exception the
// callback raises, sets the cancel token (core/cancel.hpp), so that every running simulation stops
// after its current step; run() then raises it.
class Progress {
 public:
  Progress(py::object callback, const char* unit, std::size_t total)
      : callback_(std::move(callback)), unit_(unit), total_(total), t0_(std::chrono::steady_clock::now()) {
    const bool is_bool = py::isinstance<py::bool_>(callback_);
    if (!callback_.is_none() && !is_bool && !PyCallable_Check(callback_.ptr()))
      throw InputError(
          "progress: expected None (stage lines on stderr), False (quiet) or a callable taking a dict, "
          "not a " +
          std::string(py::str(callback_.get_type())));
    quiet_ = is_bool && !callback_.cast<bool>();
    if (is_bool) callback_ = py::none();
  }
  void report(long point, const engine::RunStatus& s) {
    if (quiet_ || token_.requested.load()) return;
    if (callback_.is_none()) {
      std::lock_guard<std::mutex> lock(mu_);
      std::string& last = stage_[{point, s.seed}];
      if (last == s.stage) return;
      last = s.stage;
      const std::string where = point >= 0 ? "point " + std::to_string(point + 1) + " seed " : "seed ";
      std::fprintf(stderr, "demcal: %s%llu: %s (t = %.3f s) [%s]\n", where.c_str(),
                   static_cast<unsigned long long>(s.seed), s.stage.c_str(), s.time, summary().c_str());
      return;
    }
    py::gil_scoped_acquire gil;
    if (error_) return;
    try {
      py::dict d;
      if (point >= 0) d["point"] = point;
      d["seed"] = s.seed, d["stage"] = s.stage, d["time"] = s.time;
      const std::size_t done = done_.load();
      const double elapsed = seconds();
      d["done"] = done, d["total"] = total_, d["unit"] = unit_;
      d["fraction"] = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 0.0;
      d["elapsed_s"] = elapsed;
      if (done > 0)
        d["eta_s"] = elapsed / static_cast<double>(done) * static_cast<double>(total_ - done);
      else
        d["eta_s"] = py::none();
      callback_(d);
    } catch (py::error_already_set& e) {
      keep(std::move(e));
    }
  }
  // A seed or point has ended (from a worker thread).
  void finished_one() { ++done_; }
  // Runs `work` off the interpreter's thread, honouring Ctrl-C within about 0.1 s plus one step.
  template <class Work>
  void run(Work&& work) {
    std::exception_ptr failure;
    std::promise<void> finished;
    std::future<void> ended = finished.get_future();
    {
      py::gil_scoped_release nogil;
      std::thread worker([&] {
        const CancelScope scope(&token_);
        try {
          work();
        } catch (...) {
          failure = std::current_exception();
        }
        finished.set_value();
      });
      while (ended.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) keep(py::error_already_set());
      }
      worker.join();
    }
    if (error_) {  // KeyboardInterrupt, or what the callback raised: the results are discarded
      auto e = std::move(error_);
      throw *e;
    }
    if (failure) std::rethrow_exception(failure);
  }

 private:
  void keep(py::error_already_set&& e) {  // with the GIL held
    if (!error_) error_ = std::make_unique<py::error_already_set>(std::move(e));
    token_.requested = true;
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  std::string summary() const {
    const std::size_t done = done_.load();
    const double elapsed = seconds();
    char b[160];
    if (done > 0)
      std::snprintf(b, sizeof b, "%zu/%zu %s done, elapsed %.0f s, ETA %.0f s", done, total_, unit_, elapsed,
                    elapsed / static_cast<double>(done) * static_cast<double>(total_ - done));
    else
      std::snprintf(b, sizeof b, "0/%zu %s done, elapsed %.0f s", total_, unit_, elapsed);
    return b;
  }

  py::object callback_;
  const char* unit_;
  std::size_t total_;
  std::chrono::steady_clock::time_point t0_;
  std::atomic<std::size_t> done_{0};
  bool quiet_ = false;
  CancelToken token_;
  std::mutex mu_;
  std::map<std::pair<long, std::uint64_t>, std::string> stage_;
  std::unique_ptr<py::error_already_set> error_;
};

// ---- run_study: what the command line runs -----------------------------------------------------

py::object toml_to_py(const toml::node& n);
py::dict table_to_py(const toml::table& t) {
  py::dict d;
  for (const auto& [k, v] : t) d[py::str(std::string(k.str()))] = toml_to_py(v);
  return d;
}
py::object toml_to_py(const toml::node& n) {
  if (const auto* t = n.as_table()) return table_to_py(*t);
  if (const auto* a = n.as_array()) {
    py::list l;
    for (const auto& x : *a) l.append(toml_to_py(x));
    return l;
  }
  if (const auto v = n.value_exact<bool>()) return py::bool_(*v);
  if (const auto v = n.value_exact<std::int64_t>()) return py::int_(*v);
  if (const auto v = n.value<double>()) return py::float_(*v);
  if (const auto v = n.value<std::string>()) return py::str(*v);
  return py::none();
}

// A CSV table of the command's as {column: [values]} (numbers where a cell is one, else its text).
py::dict csv_to_py(const std::string& path) {
  const io::CsvTable t = io::read_csv_table(path);
  py::dict d;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    py::list col;
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      const std::string& text = t.text[r][c];
      if (std::isnan(t.rows[r][c]) && text != "nan" && text != "NaN")
        col.append(py::str(text));
      else
        col.append(t.rows[r][c]);
    }
    d[py::str(t.columns[c])] = col;
  }
  return d;
}

// What the command wrote that a caller reads first: its result, table or summary.
py::object study_result(const std::string& method, const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  const auto toml_of = [](const fs::path& p) -> py::object { return table_to_py(toml::parse_file(p.string())); };
  if (method == "calibrate" && fs::exists(out / "result.toml")) return toml_of(out / "result.toml");
  if (method == "sweep") return csv_to_py((out / "sweep.csv").string());
  if (method == "scaling") return csv_to_py((out / "scaling.csv").string());
  if (method == "run" && fs::exists(out / "ensemble.toml")) return toml_of(out / "ensemble.toml");
  if (method == "run" && fs::exists(out / "summary.toml")) return toml_of(out / "summary.toml");
  if (method == "sensitivity") {
    py::dict d;
    for (const char* f : {"morris", "sobol", "surrogate"})
      if (fs::exists(out / (std::string(f) + ".csv"))) d[f] = csv_to_py((out / (std::string(f) + ".csv")).string());
    return d;
  }
  return py::none();
}

py::dict run_study(const py::object& study, const py::object& out, const std::string& method_arg, bool resume,
                   bool quiet) {
  namespace fs = std::filesystem;
  auto [text, source] = study_text(study);
  const toml::table root = io::parse_toml(text, source);
  engine::check_study_method(method_arg);  // before anything is written
  std::string dir = out.is_none() ? "" : std::string(py::str(py::module_::import("os").attr("fspath")(out)));
  if (dir.empty()) {
    const auto d = root["output"]["directory"].value<std::string>();
    if (!d) throw InputError(source + ": no [output] directory; give run_study(..., out = 'DIR')");
    dir = *d;
  }
  // a dict or text is written beside the working directory's other files (its relative paths are
  // relative to the working directory), and removed afterwards
  std::string path = source;
  const bool temporary = source.front() == '<';
  if (temporary) {
    path = (fs::current_path() / (".demcal_study_" + std::to_string(::getpid()) + ".toml")).string();
    std::ofstream f(path);
    f << text;
    f.close();
    if (!f)
      throw OutputError("run_study: cannot write the study to '" + path +
                        "' (the working directory must be writable: its relative paths are relative to it)");
  }
  struct Remove {
    std::string p;
    bool on;
    ~Remove() {
      std::error_code ec;
      if (on) fs::remove(p, ec);
    }
  } remove{path, temporary};
  Progress p(py::bool_(!quiet), "studies", 1);
  engine::StudyRun run;
  p.run([&] {
    const report::ScopedSink sink(report::terminal());
    run = engine::run_study({.method = method_arg, .config = path, .out_dir = dir, .resume = resume, .quiet = quiet});
    p.finished_one();
  });
  const std::string& method = run.method;
  const int status = run.status;
  py::dict r;
  r["method"] = method, r["out"] = dir, r["status"] = status;
  py::list files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir)) files.append(e.path().filename().string());
  files.attr("sort")();
  r["files"] = files;
  r["result"] = study_result(method, dir);
  return r;
}

// ---- the functions -----------------------------------------------------------------------------

py::list experiments_list() {
  py::list out;
  for (const auto& e : experiments::experiment_registry()) {
    py::dict d;
    d["name"] = e.name, d["description"] = e.description;
    out.append(d);
  }
  return out;
}

py::list inputs_of(const std::string& name) {
  const auto e = experiments::make_experiment(name);
  py::list out;
  for (const FieldInfo& f : e->inputs()) {
    py::dict d;
    d["name"] = f.name, d["unit"] = f.unit, d["lo"] = f.lo, d["hi"] = f.hi;
    d["lo_open"] = f.lo_open, d["hi_open"] = f.hi_open;
    d["value"] = e->get(f.name), d["meaning"] = f.meaning;
    out.append(d);
  }
  for (const auto& o : e->option_names()) {
    py::dict d;
    d["name"] = o, d["unit"] = "option";
    out.append(d);
  }
  return out;
}

void set_inputs(experiments::Experiment& e, const py::dict& inputs) {
  const std::vector<std::string> options = e.option_names();
  for (const auto& [k, v] : inputs) {
    const std::string key = k.cast<std::string>();
    const bool is_option = std::find(options.begin(), options.end(), key) != options.end();
    if (is_option) {
      if (py::isinstance<py::bool_>(v))
        e.set_option(key, v.cast<bool>() ? "true" : "false");
      else
        e.set_option(key, py::str(v).cast<std::string>());
      continue;
    }
    if (py::isinstance<py::bool_>(v) || (!py::isinstance<py::float_>(v) && !py::isinstance<py::int_>(v)))
      throw InputError("input " + key + " of the " + e.name() + " test: expected a number, not " +
                       std::string(py::str(v.get_type())) +
                       (py::isinstance<py::bool_>(v) ? " (True is not 1.0 here)" : ""));
    e.set(key, v.cast<double>());
  }
}

py::list run_experiment(const std::string& name, const py::dict& inputs, const std::vector<std::uint64_t>& seeds,
                        int threads_per_run, int parallel_runs, const std::string& packing_dir,
                        const py::object& frames, const py::object& progress, bool raise_on_failure) {
  std::unique_ptr<experiments::Experiment> e = experiments::make_experiment(name);
  set_inputs(*e, inputs);
  e->fix_packing_inputs();
  if (!frames.is_none()) {
    const py::dict f = frames.cast<py::dict>();
    measure::FrameRequest req;
    req.times = f["times"].cast<std::vector<double>>();
    const py::dict g = f["grid"].cast<py::dict>();
    const auto grid =
        measure::make_displacement_grid(g["x0"].cast<double>(), g["z0"].cast<double>(), g["dx"].cast<double>(),
                                        g["dz"].cast<double>(), g["nx"].cast<int>(), g["nz"].cast<int>());
    req.grids.assign(req.times.size(), grid);
    if (f.contains("window")) req.window = f["window"].cast<double>();
    e->request_frames(req);
  }
  engine::SeedEvaluatorSettings s;
  s.seeds = seeds, s.threads_per_run = threads_per_run, s.parallel_runs = parallel_runs, s.packing_dir = packing_dir;
  const engine::SeedEvaluator ev(s);
  Progress p(progress, "seeds", seeds.size());
  std::vector<engine::SeedRun> runs;
  p.run([&] {
    runs = ev.evaluate(
        *e, [&](const engine::RunStatus& st) { p.report(-1, st); }, [&](const engine::SeedRun&) { p.finished_one(); });
  });
  const std::string failures = engine::gather_failures(runs);
  if (raise_on_failure && !failures.empty()) throw SimulationError(name + ": " + failures, 0);
  py::list out;
  for (const auto& r : runs) out.append(measurements_dict(r));
  return out;
}

py::list evaluate_batch(const py::object& study, const py::list& points, int parallel_points,
                        const std::string& packing_dir, const py::object& progress) {
  const auto [text, source] = study_text(study);
  if (!engine::is_joint_study(text))
    throw InputError(source +
                     ": evaluate_batch takes a study of the calibration engine ([experiment.<name>] tables and "
                     "[[objective]] tables; engine/joint_study.hpp), e.g. experiments/joint/joint.toml");
  const engine::JointStudy s = engine::load_joint_study(text, source);
  // the points' names: those of the first point, in its order; every point must give the same
  std::vector<std::string> names;
  std::vector<calib::BatchPoint> batch;
  std::set<std::string> known;
  for (const auto& [n, e] : s.experiments)
    for (const FieldInfo& f : e->inputs()) known.insert(f.name);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const py::dict p = points[i].cast<py::dict>();
    std::vector<std::string> these;
    calib::BatchPoint b;
    b.index = i;
    for (const auto& [k, v] : p) {
      const std::string key = k.cast<std::string>();
      if (!known.count(key)) {
        std::string list;
        for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
        throw InputError("point " + std::to_string(i + 1) + ": '" + key + "' is not an input of the study's " +
                         "experiments (known: " + list + ")");
      }
      if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
        throw InputError("point " + std::to_string(i + 1) + ": '" + key + "' must be a number, not a " +
                         std::string(py::str(v.get_type())));
      const double x = v.cast<double>();
      for (const calib::Parameter& q : s.parameters)
        if (q.name == key && !(x >= q.lo && x <= q.hi))
          throw InputError("point " + std::to_string(i + 1) + ": " + key + " = " + io::num(x) +
                           " is outside the study's range [" + io::num(q.lo) + ", " + io::num(q.hi) +
                           "] ([[parameter]] " + key + "); not run");
      these.push_back(key);
      b.x.push_back(x);
    }
    if (i == 0) names = these;
    if (these != names)
      throw InputError("point " + std::to_string(i + 1) + " names other inputs than point 1 (every point must give " +
                       "the same keys)");
    batch.push_back(std::move(b));
  }
  const engine::Engine eng(s, packing_dir);
  calib::BatchSettings bs;
  const int per_point = std::max(1, eng.evaluator().concurrent_runs() * s.evaluation.threads_per_run);
  bs.slots = parallel_points > 0 ? parallel_points : std::max(1, calib::cores_of_this_process() / per_point);
  bs.threads_per_evaluation = per_point;
  std::vector<Evaluation> results(batch.size());
  std::vector<std::size_t> todo(batch.size());
  for (std::size_t i = 0; i < todo.size(); ++i) todo[i] = i;
  Progress prog(progress, "points", batch.size());
  prog.run([&] {
    calib::run_batch(
        batch, todo,
        [&](const calib::BatchPoint& b) {
          Evaluation e = eng.evaluate(
              names, b.x, [&](const engine::RunStatus& st) { prog.report(static_cast<long>(b.index), st); });
          e.index = static_cast<std::int64_t>(b.index);
          return e;
        },
        bs,
        [&](const calib::BatchResult& r) {
          results[r.index] = r.evaluation;
          prog.finished_one();
        });
  });
  py::list out;
  for (const auto& e : results) out.append(evaluation_dict(e, names));
  return out;
}

py::dict read_log(const std::string& path) {
  const io::EvaluationLogContents c = io::read_evaluation_log(path);
  py::dict d;
  d["parameter_names"] = c.parameter_names;
  d["config"] = c.config;
  py::list evs;
  for (const auto& e : c.evaluations) evs.append(evaluation_dict(e, c.parameter_names));
  d["evaluations"] = evs;
  return d;
}

py::dict read_state(const std::string& path) {
  io::CheckpointMeta meta;
  const World w = io::read_checkpoint(path, &meta);
  py::dict d = world_dict(w);
  d["config"] = meta.config_text;
  py::dict extra;
  for (const auto& [k, v] : meta.extra) extra[py::str(k)] = v;
  d["meta"] = extra;
  return d;
}

// piv.h5 of `demcal piv`: one group per frame (frame_0000, ...), read in order.
py::dict read_piv(const std::string& path) {
  const io::H5File f(path, io::H5File::Mode::Read);
  py::dict d;
  d["m_per_px"] = f.attr_double("/", "m_per_px");
  d["axes"] = f.attr_string("/", "axes");
  d["config"] = f.attr_string("/", "config");
  py::list frames;
  for (int k = 0;; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%04d", k);
    if (!f.exists(name)) break;
    py::dict fr;
    fr["frame"] = k;
    fr["time_s"] = f.attr_double(name, "time_s");
    fr["reference_frame"] = f.attr_int64(name, "reference_frame");
    for (const char* key : {"x_px", "y_px", "u_px", "v_px", "du_px", "dv_px", "zncc", "valid", "exx", "ezz", "exz",
                            "volumetric", "max_shear"})
      fr[key] = array_of(f.read_doubles(std::string(name) + "/" + key));
    frames.append(fr);
  }
  if (frames.empty()) throw InputError(path + ": no PIV frame (frame_0000) in it: not a piv.h5 of `demcal piv`");
  d["frames"] = frames;
  return d;
}

// numpy first: an interpreter without it learns so at import, not after a run (issue 30 item 4)
void require_numpy() {
  try {
    py::module_::import("numpy");
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_ImportError)) throw;
    const std::string exe = py::str(py::module_::import("sys").attr("executable"));
    throw py::import_error("demcal needs numpy, which this interpreter (" + exe +
                           ") cannot import. Use Debian's /usr/bin/python3 (bash scripts/setup installs "
                           "python3-numpy and python3-optuna for it), or install numpy into " +
                           exe + ".");
  }
}

}  // namespace

PYBIND11_MODULE(demcal, m) {
  require_numpy();
  m.doc() =
      "demcal: calibration of granular DEM micro-parameters (lifting-cylinder angle of repose, sinkhole "
      "trapdoor PIV fields) with its own DEM core. Functions: experiments, inputs, run_experiment, "
      "evaluate_batch, run_study, read_evaluation_log, read_checkpoint, read_piv.";
  m.attr("__version__") = DEMCAL_VERSION;
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<SimulationError>(m, "SimulationError", PyExc_RuntimeError);
  py::register_exception<OutputError>(m, "OutputError", PyExc_OSError);
  // the kernels' clone (DEMCAL_ISA or the CPU's best): a bad DEMCAL_ISA fails the import, not a run
  m.attr("kernels") = kernel_isa();

  m.def("experiments", &experiments_list, "The experiments a study may name: [{name, description}].");
  m.def("inputs", &inputs_of, py::arg("name"),
        "An experiment's inputs with their SI unit, physical range and default value (options: unit 'option').");
  m.def("run_experiment", &run_experiment, py::arg("name"), py::arg("inputs") = py::dict(),
        py::arg("seeds") = std::vector<std::uint64_t>{1}, py::arg("threads_per_run") = 1, py::arg("parallel_runs") = 0,
        py::arg("packing_dir") = "", py::arg("frames") = py::none(), py::arg("progress") = py::none(),
        py::arg("raise_on_failure") = false,
        R"(Runs an experiment (prepare + run) once per seed, the seeds side by side.

name: 'lifting_cylinder' or 'sinkhole' (experiments()); inputs: {input: value} in SI units, options
(e.g. contact_model, periodic_y) as strings or booleans; seeds: one packing per seed;
packing_dir: keep and re-use the packings there; frames (sinkhole): {'times': [s after the gate
opens], 'grid': {'x0', 'z0', 'dx', 'dz', 'nx', 'nz'}, 'window': m} gathers displacement grids;
progress: None (stage lines on stderr), False (quiet) or a callable taking a dict {seed, stage,
time (simulated, s), done, total, unit ('seeds'), fraction (done / total), elapsed_s, eta_s (None
until a seed has ended)}; an exception it raises stops the run at once and is raised. Ctrl-C
raises KeyboardInterrupt within about a second.
Returns one dict per seed: seed, failed, message, scalars {measurement: value} (the names of the
CLI, e.g. aor_silhouette_deg, aor_profile_deg, aor_cone_deg, void_ratio, critical_time_s), frames
[{t, x, z, u, w, valid}], state {position (N, 3), velocity, radius, id, displacement, ...}.
A failed seed comes back with failed = True unless raise_on_failure.)");
  m.def("evaluate_batch", &evaluate_batch, py::arg("study"), py::arg("points"), py::arg("parallel_points") = 0,
        py::arg("packing_dir") = "", py::arg("progress") = py::none(),
        R"(Evaluates points of a calibration-engine study side by side (threads).

study: a path, TOML text or a dict with [experiment.<name>] tables, [evaluation] and [[objective]]
tables (the format of `demcal calibrate` for engine studies); points: [{input: value}], every
point with the same keys. parallel_points: points at once (0: cores / concurrent seeds).
packing_dir: where the seeds' packings are kept and re-used ('' = made per point).
Returns one dict per point, in order: x, objective (the weighted misfit), noise (its standard
error), seeds, values, measurements {'<experiment>.<name>': per seed, 'term<i>.misfit', ...},
failed, message, wall_seconds. A failed point is returned with failed = True, not raised. A point
outside a study parameter's [lo, hi] is refused (InputError) before any runs. progress: as in
run_experiment, counted in points.)");
  m.def("run_study", &run_study, py::arg("study"), py::arg("out") = py::none(), py::arg("method") = "auto",
        py::arg("resume") = false, py::arg("quiet") = true,
        R"(Runs a study as the command line does (the same code: `demcal calibrate`, `sweep`,
`sensitivity`, `scaling` or `run` of a sinkhole case), off the interpreter's thread (the GIL
released; Ctrl-C raises KeyboardInterrupt within about a second).

study: a path, TOML text or a dict of the study file's tables (a dict's or text's relative paths
are relative to the working directory); out: the output directory (default: its [output]
directory); method: 'auto' (scaling for [scaling], run for a sinkhole case, sweep or sensitivity
for those tables without a calibration, else calibrate) or one of those names; resume: continue
from the directory's logs; quiet: no progress lines.
Returns {method, out, status (the command's exit status), files (what out holds), result}: the
parsed result.toml (calibrate), the sweep.csv or scaling.csv columns ({column: [values]}), the
case's ensemble.toml or summary.toml (run), or {morris, sobol, surrogate} tables (sensitivity).
Bad input raises InputError, as the command line's exit status 2.)");
  m.def("read_evaluation_log", &read_log, py::arg("path"),
        "An evaluation log (fit.log.h5, sweep.log.h5, ...) with its journal: {parameter_names, config, evaluations}.");
  m.def("read_checkpoint", &read_state, py::arg("path"),
        "A checkpoint or packing (checkpoint.h5, packing.h5, a pile .h5): the particles as arrays, time, config.");
  m.def("read_piv", &read_piv, py::arg("path"),
        "piv.h5 of `demcal piv`: {m_per_px, axes, config, frames: [{frame, time_s, x_px, y_px, u_px, v_px, ...}]}.");
}
