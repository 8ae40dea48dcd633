// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/optimiser.hpp"

#include <algorithm>
#include <nlopt.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/error.hpp"

namespace demcal::calib {

namespace {

const std::map<std::string, nlopt::algorithm>& algorithms() {
  static const std::map<std::string, nlopt::algorithm> m = {
      {"bobyqa", nlopt::LN_BOBYQA}, {"neldermead", nlopt::LN_NELDERMEAD}, {"sbplx", nlopt::LN_SBPLX},
      {"cobyla", nlopt::LN_COBYLA}, {"directl", nlopt::GN_DIRECT_L},
  };
  return m;
}

nlopt::algorithm find_algorithm(const std::string& name) {
  auto it = algorithms().find(name);
  if (it == algorithms().end())
    throw InputError("unknown optimisation algorithm '" + name + "' (known: " + algorithm_names() + ")");
  return it->second;
}

std::string reason_text(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "objective reached the stop value";
    case nlopt::FTOL_REACHED:
      return "objective tolerance reached";
    case nlopt::XTOL_REACHED:
      return "parameter tolerance reached";
    case nlopt::MAXEVAL_REACHED:
      return "evaluation budget used up";
    case nlopt::MAXTIME_REACHED:
      return "time budget used up";
    case nlopt::ROUNDOFF_LIMITED:
      return "round-off limited (the objective's noise stops further progress)";
    case nlopt::FORCED_STOP:
      return "stopped";
    default:
      return "NLopt error " + std::to_string(static_cast<int>(r));
  }
}

bool same_point(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::fabs(a[k] - b[k]) > 1e-12 * std::max(1.0, std::fabs(a[k]))) return false;
  return true;
}

struct Run {
  const Objective* objective;
  EvaluationStore* store;
  const OptimiserSettings* settings;
  const std::function<void(const Progress&)>* progress;
  std::size_t calls = 0;
  CalibrationResult result;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::string stop_message;
};

double evaluate(const std::vector<double>& x, std::vector<double>&, void* data) {
  Run& run = *static_cast<Run*>(data);
  const auto& stored = run.store->evaluations();
  Evaluation e;
  bool replayed = false;
  if (run.calls < stored.size()) {
    if (!same_point(stored[run.calls].x, x)) {
      std::ostringstream s;
      s << "the evaluation log does not match this calibration at evaluation " << run.calls + 1
        << " (different parameters were proposed): resume with the same config, or start a new log";
      run.stop_message = s.str();
      throw nlopt::forced_stop();
    }
    e = stored[run.calls];
    replayed = true;
  } else {
    const auto t = std::chrono::steady_clock::now();
    try {
      e = (*run.objective)(x);
    } catch (const SimulationError& err) {
      e = Evaluation{};
      e.failed = true;
      e.message = err.what();
    }
    e.x = x;
    e.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    if (e.failed) e.objective = run.settings->failure_penalty;
    run.store->append(e);
  }
  ++run.calls;
  ++run.result.evaluations;
  if (replayed) ++run.result.replayed;
  if (e.failed) ++run.result.failed;
  if (!e.failed && (run.result.best_x.empty() || e.objective < run.result.best_objective)) {
    run.result.best_objective = e.objective;
    run.result.best_x = x;
  }
  if (*run.progress) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - run.t0).count();
    (*run.progress)({static_cast<int>(run.calls), run.settings->max_evaluations, replayed, &e,
                     run.result.best_objective, &run.result.best_x, elapsed});
  }
  if (!e.failed && run.settings->stop_when) {
    const std::string why = run.settings->stop_when(e);
    if (!why.empty()) {
      run.stop_message = why;
      throw nlopt::forced_stop();
    }
  }
  if (e.failed && run.settings->stop_on_failure) {
    run.stop_message = "evaluation " + std::to_string(run.calls) + " failed and stop_on_failure is set: " + e.message;
    throw nlopt::forced_stop();
  }
  return e.objective;
}

// The root of st.residual over one parameter (see OptimiserSettings::residual). Returns
// MAXEVAL_REACHED, XTOL_REACHED or FAILURE (with run.stop_message); a stop_when reason arrives
// as nlopt::forced_stop from evaluate(), for the caller to catch.
nlopt::result secant_search(Run& run, double x0, double lo, double hi, double step) {
  const OptimiserSettings& st = *run.settings;
  auto residual_at = [&](double x, double& r) {
    std::vector<double> xv{x}, grad;
    evaluate(xv, grad, &run);
    const Evaluation& e = run.store->evaluations()[run.calls - 1];
    r = e.failed ? NAN : st.residual(e);
    if (!std::isfinite(r)) {
      run.stop_message = "the secant search needs a finite residual, and evaluation " + std::to_string(run.calls) +
                         " gave none" + (e.failed ? " (it failed: " + e.message + ")" : "");
      return false;
    }
    return true;
  };
  auto budget_left = [&] { return static_cast<int>(run.calls) < st.max_evaluations; };
  double a = x0, ra = 0;
  std::vector<double> xs, rs;  // every point so far
  if (!residual_at(a, ra)) return nlopt::FAILURE;
  xs.push_back(a), rs.push_back(ra);
  if (!budget_left()) return nlopt::MAXEVAL_REACHED;
  double b = a + step <= hi ? a + step : a - step;
  b = std::clamp(b, lo, hi);
  double rb = 0;
  if (!residual_at(b, rb)) return nlopt::FAILURE;
  xs.push_back(b), rs.push_back(rb);
  bool bracketed = (ra < 0) != (rb < 0);
  // Before a bracket, the step is towards the root of the least-squares line through every point
  // so far (from the two first points, the secant): a noisy residual gives two close points a
  // slope of any sign, while the line through all of them keeps the trend.
  const auto line_root = [&](double& c) {
    const std::size_t n = xs.size();
    double mx = 0, mr = 0;
    for (std::size_t i = 0; i < n; ++i) mx += xs[i] / n, mr += rs[i] / n;
    double sxx = 0, sxr = 0;
    for (std::size_t i = 0; i < n; ++i) sxx += (xs[i] - mx) * (xs[i] - mx), sxr += (xs[i] - mx) * (rs[i] - mr);
    if (!(sxx > 0) || sxr == 0) return false;
    c = mx - mr * sxx / sxr;
    return std::isfinite(c);
  };
  while (budget_left()) {
    double c;
    if (!bracketed && xs.size() > 2 && line_root(c)) {
      // from the point nearest the root so far
    } else if (rb == ra) {  // flat: step on, away from a
      c = b + (b - a);
    } else {
      c = b - rb * (b - a) / (rb - ra);
    }
    if (!bracketed) {  // extrapolation: at most four times the last step, inside the range
      const double reach = 4 * std::fabs(b - a);
      c = std::clamp(c, b - reach, b + reach);
      c = std::clamp(c, lo, hi);
      if (std::fabs(c - b) < 1e-15 * std::max(1.0, std::fabs(b)) && (c == lo || c == hi)) {
        run.stop_message =
            "the residual keeps its sign up to the bound " + std::to_string(c) + ": the target lies outside the range";
        return nlopt::FAILURE;
      }
    }
    if (std::fabs(c - b) < st.xtol_abs) return nlopt::XTOL_REACHED;
    double rc = 0;
    if (!residual_at(c, rc)) return nlopt::FAILURE;
    xs.push_back(c), rs.push_back(rc);
    if (bracketed) {  // Illinois: keep the bracket [a, b] around the root
      if ((rc < 0) != (rb < 0))
        a = b, ra = rb;
      else
        ra *= 0.5;
    } else if ((rc < 0) != (rb < 0)) {
      bracketed = true, a = b, ra = rb;
    } else if (std::fabs(rc) > std::fabs(rb) && std::fabs(rb) < std::fabs(ra)) {
      // moved the wrong way (noise): keep the better point as b
      a = c, ra = rc;
      continue;
    } else {
      a = b, ra = rb;
    }
    b = c, rb = rc;
  }
  return nlopt::MAXEVAL_REACHED;
}

}  // namespace

std::string algorithm_names() {
  std::string s;
  for (const auto& [k, v] : algorithms()) s += (s.empty() ? "" : ", ") + k;
  return s + ", directl+<local>, secant";
}

void check_algorithm(const std::string& name) {
  const auto plus = name.find('+');
  if (name == "secant") return;
  if (plus == std::string::npos) {
    find_algorithm(name);
    return;
  }
  find_algorithm(name.substr(0, plus));
  find_algorithm(name.substr(plus + 1));
}

namespace {

void check_calibration(const std::vector<Parameter>& params, const OptimiserSettings& st,
                       const EvaluationStore& store) {
  if (params.empty()) throw InputError("calibration: no parameters to fit");
  std::set<std::string> names;
  for (const auto& p : params) {
    if (!names.insert(p.name).second) throw InputError("calibration: parameter '" + p.name + "' is given twice");
    if (!(p.lo < p.hi)) throw InputError("calibration: parameter '" + p.name + "' needs lo < hi");
    if (!(p.initial >= p.lo && p.initial <= p.hi))
      throw InputError("calibration: parameter '" + p.name + "': initial value is outside [lo, hi]");
  }
  if (st.max_evaluations < 1) throw InputError("calibration: max_evaluations must be >= 1");
  for (const auto& e : store.evaluations())
    if (e.x.size() != params.size())
      throw InputError("calibration: the evaluation log holds points with " + std::to_string(e.x.size()) +
                       " parameters, this calibration has " + std::to_string(params.size()));
}

// The box of the search: bounds, start and initial steps. BOBYQA (Powell 2009) shifts an x_k
// within its initial radius of a bound to bound + radius; a start 0.03 above a bound with a step of
// 0.05 would first be evaluated at 0.05, so there the step is cut.
struct SearchBox {
  std::vector<double> lo, hi, x, step;
};
SearchBox search_box(const std::vector<Parameter>& params, const OptimiserSettings& st) {
  const std::size_t n = params.size();
  SearchBox b{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
  for (std::size_t k = 0; k < n; ++k) {
    b.lo[k] = params[k].lo;
    b.hi[k] = params[k].hi;
    b.x[k] = params[k].initial;
    b.step[k] = st.initial_step > 0 ? st.initial_step : 0.1 * (b.hi[k] - b.lo[k]);
  }
  if (st.algorithm == "bobyqa")
    for (std::size_t k = 0; k < n; ++k) {
      const double room = std::min(b.x[k] - b.lo[k], b.hi[k] - b.x[k]);
      if (room > 0 && room < b.step[k]) b.step[k] = std::max(room, 0.1 * b.step[k]);
    }
  return b;
}

// One NLopt stage from b.x (updated to its answer) within `budget` evaluations.
nlopt::result nlopt_stage(Run& run, const OptimiserSettings& st, SearchBox& b, nlopt::algorithm a, int budget) {
  const std::size_t n = b.x.size();
  std::vector<double>& lo = b.lo;
  std::vector<double>& hi = b.hi;
  std::vector<double>& x = b.x;
  const std::vector<double>& step = b.step;
  nlopt::opt opt(a, static_cast<unsigned>(n));
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(evaluate, &run);
  opt.set_xtol_abs(std::vector<double>(n, st.xtol_abs));
  if (st.ftol_abs > 0) opt.set_ftol_abs(st.ftol_abs);
  opt.set_maxeval(budget);
  if (a != nlopt::GN_DIRECT_L) opt.set_initial_step(step);
  double f = 0;
  nlopt::result r;
  try {
    r = opt.optimize(x, f);
  } catch (const nlopt::forced_stop&) {
    r = nlopt::FORCED_STOP;
  } catch (const nlopt::roundoff_limited&) {
    r = nlopt::ROUNDOFF_LIMITED;
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("calibration: NLopt refused the settings: ") + e.what());
  }
  return r;
}

}  // namespace

CalibrationResult calibrate(const std::vector<Parameter>& params, const OptimiserSettings& st,
                            const Objective& objective, EvaluationStore& store,
                            const std::function<void(const Progress&)>& progress) {
  check_calibration(params, st, store);
  const std::size_t n = params.size();
  SearchBox box = search_box(params, st);
  Run run{&objective, &store, &st, &progress, 0, {}, std::chrono::steady_clock::now(), {}};
  std::string global = st.algorithm, local;
  if (auto plus = st.algorithm.find('+'); plus != std::string::npos) {
    global = st.algorithm.substr(0, plus);
    local = st.algorithm.substr(plus + 1);
    find_algorithm(local);
  }
  auto stage = [&](nlopt::algorithm a, int budget) { return nlopt_stage(run, st, box, a, budget); };
  nlopt::result r;
  if (global == "secant") {
    if (n != 1)
      throw InputError("calibration: algorithm 'secant' fits one parameter; this calibration has " + std::to_string(n));
    if (!st.residual) throw InputError("calibration: algorithm 'secant' needs a target to reach (a signed residual)");
    if (!local.empty()) throw InputError("calibration: algorithm 'secant' takes no local stage");
    try {
      r = secant_search(run, box.x[0], box.lo[0], box.hi[0], box.step[0]);
    } catch (const nlopt::forced_stop&) {
      r = nlopt::FORCED_STOP;
    }
  } else if (local.empty()) {
    r = stage(find_algorithm(global), st.max_evaluations);
  } else {
    const int first = st.max_evaluations / 2;
    r = stage(find_algorithm(global), first);
    if (r != nlopt::FORCED_STOP && !run.result.best_x.empty()) {
      box.x = run.result.best_x;
      r = stage(find_algorithm(local), st.max_evaluations - run.result.evaluations);
    }
  }
  if (!run.stop_message.empty() && (r == nlopt::FORCED_STOP || r == nlopt::FAILURE)) {  // FAILURE: the secant's reason
    if (run.stop_message.rfind("the evaluation log", 0) == 0) throw InputError("calibration: " + run.stop_message);
    run.result.stop_reason = run.stop_message;
  } else {
    run.result.stop_reason = reason_text(r);
  }
  if (run.result.best_x.empty())
    throw SimulationError("calibration: every evaluation failed; the last: " +
                              (store.evaluations().empty() ? std::string("none") : store.evaluations().back().message),
                          0);
  return run.result;
}

}  // namespace demcal::calib
