// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/sinkhole_case.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "io/field_reader.hpp"
#include "io/optimiser_reader.hpp"
#include "io/realisations_reader.hpp"
#include "io/toml_reader.hpp"

namespace demcal::engine {

using namespace demcal::experiments;  // the experiments this reader and runner serve

namespace fs = std::filesystem;

void set_spec_field(SinkholeSpec& s, const std::string& name, double value) { sinkhole_fields().set(s, name, value); }

namespace {
const FieldSchema& schema() {
  static const FieldSchema s = sinkhole_fields().schema();
  return s;
}
}  // namespace

const std::vector<std::string>& sinkhole_summary_measurements() {
  static const std::vector<std::string> names = {
      "critical_time_s",        "stage2_s",     "stage3_s",       "stage4_s",         "void_ratio_core",
      "void_ratio_whole_layer", "lost_mass_kg", "lost_particles", "surface_height_m", "particles"};
  return names;
}

bool is_sinkhole_case(const std::string& text) {
  try {
    return toml::parse(text).contains("sinkhole");
  } catch (const toml::parse_error&) {
    return false;  // the scene loader reports the syntax error
  }
}

namespace {

io::OptimiserKeys no_penalty() {  // a case's searches have no failure penalty to set
  io::OptimiserKeys k;
  k.penalty = false;
  return k;
}

void read_packing_table(const toml::table* pt, const std::string& source, SinkholeCase& c) {
  io::Reader r(*pt, source + ", [packing]");
  c.target_void_ratio = r.number("target_void_ratio", NAN, 0.2, 2.0);
  c.tolerance = r.number("tolerance", 0.01, 1e-4, 0.5);
  c.column_width = r.number("column_width", c.column_width, 0.0, 10.0);
  c.reuse_fit = r.boolean("reuse_fit", c.reuse_fit);
  calib::OptimiserSettings o;
  o.algorithm = "", o.max_evaluations = c.max_evaluations, o.xtol_abs = c.xtol, o.initial_step = c.initial_step;
  o = io::read_optimiser(r, o, no_penalty());
  c.algorithm = o.algorithm, c.max_evaluations = o.max_evaluations, c.xtol = o.xtol_abs,
  c.initial_step = o.initial_step;
  for (const io::ParameterRow& row :
       io::read_parameter_tables(r, *pt, "parameter", source + ", [[packing.parameter]]", schema(),
                                 sinkhole_fields().unknown_phrase(), {.also = true}))
    c.fit.push_back({{row.name, row.lo, row.hi, row.initial}, row.also});
  r.finish();
  if (!std::isnan(c.target_void_ratio) && c.fit.empty())
    throw InputError(source + ", [packing]: a target_void_ratio needs at least one [[packing.parameter]] to vary");
  if (c.algorithm.empty()) c.algorithm = c.fit.size() == 1 ? "secant" : "bobyqa";
  if (c.algorithm == "secant" && c.fit.size() != 1)
    throw InputError(source + ", [packing]: key 'algorithm': value \"secant\" fits one [[packing.parameter]], " +
                     std::to_string(c.fit.size()) + " are given (use bobyqa, cobyla, ...)");
}

void read_render_table(const toml::table* rt, const std::string& source, SinkholeCase& c) {
  io::Reader r(*rt, source + ", [render]");
  c.render.times = r.numbers("times");
  for (double t : c.render.times)
    if (!(t >= 0)) r.fail("times", "times after the gate opened must be >= 0");
  c.render.px_per_m = r.number("px_per_m", c.render.px_per_m, 100, 1e6);
  if (r.has("window")) {
    const auto w = r.numbers("window", 4);
    c.render.x0 = w[0], c.render.x1 = w[1], c.render.z0 = w[2], c.render.z1 = w[3];
    if (!(w[1] > w[0] && w[3] > w[2])) r.fail("window", "expected [x0, x1, z0, z1] with x1 > x0 and z1 > z0 (m)");
  }
  r.finish();
}

void read_calibrate_table(const toml::table* ct, const std::string& source, SinkholeCase& c) {
  io::Reader r(*ct, source + ", [calibrate]");
  CalibrateSpec& k = c.calibrate;
  k.present = true;
  const std::string objective = r.string("objective", "piv_field");
  if (objective != "piv_field")
    r.fail("objective", "the sinkhole test calibrates to \"piv_field\" only (got \"" + objective + "\")");
  const fs::path base = fs::path(source).parent_path();
  auto rel = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string();
  };
  if (!r.has("measured")) r.fail("measured", "missing: the measured field files, one per time");
  for (const std::string& m : r.strings("measured", 0)) k.measured.push_back(rel(m));
  k.times = r.numbers("times");
  if (k.times.size() != k.measured.size())
    r.fail("times",
           std::to_string(k.times.size()) + " times for " + std::to_string(k.measured.size()) + " measured fields");
  k.x = r.string("x", k.x), k.y = r.string("y", k.y), k.u = r.string("u", k.u), k.v = r.string("v", k.v);
  k.valid = r.string("valid", k.valid), k.units = r.string("units", k.units);
  k.y_down = r.boolean("y_down", k.y_down);
  k.both_components = r.boolean("both_components", k.both_components);
  k.window = r.number("window", 0.0, 0.0, 1.0);
  k.packing = rel(r.string("packing"));
  calib::OptimiserSettings o;
  o.algorithm = k.algorithm, o.max_evaluations = k.max_evaluations, o.xtol_abs = k.xtol, o.initial_step = 0.0;
  o = io::read_optimiser(r, o, no_penalty());
  k.algorithm = o.algorithm, k.max_evaluations = o.max_evaluations, k.xtol = o.xtol_abs,
  k.initial_step = o.initial_step;
  for (const io::ParameterRow& row : io::read_parameter_tables(
           r, *ct, "parameter", source + ", [[calibrate.parameter]]", schema(), sinkhole_fields().unknown_phrase()))
    k.parameters.push_back({row.name, row.lo, row.hi, row.initial});
  if (k.parameters.empty()) r.fail("parameter", "no [[calibrate.parameter]] to fit");
  r.finish();
}

}  // namespace

SinkholeCase load_sinkhole_case(const std::string& text, const std::string& source) {
  SinkholeCase c;
  c.source = source, c.text = text;
  c.name = fs::path(source).stem().string();
  const toml::table root = io::parse_toml(text, source);
  io::Reader top(root, source);
  const toml::table* st = top.table("sinkhole");
  if (!st) top.fail("sinkhole", "missing [sinkhole] table");
  {
    io::Reader r(*st, source + ", [sinkhole]");
    for (const auto& [name, v] : io::read_fields(r, *st, schema())) set_spec_field(c.spec, name, v);
    c.spec.periodic_y = r.boolean("periodic_y", c.spec.periodic_y);
    c.spec.compaction = r.string("compaction", c.spec.compaction);
    c.spec.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, (1LL << 62)));
    c.spec.threads = static_cast<int>(r.integer("threads", 0, 0, 1024));
    if (r.has("strain_times")) c.spec.strain_times = r.numbers("strain_times");
    for (double T : c.spec.strain_times)
      if (!(T > 0)) r.fail("strain_times", "normalised times T = t / T_c must be > 0");
    r.finish();
  }
  if (const toml::table* pt = top.table("packing")) read_packing_table(pt, source, c);
  if (const toml::table* rt = top.table("render")) read_render_table(rt, source, c);
  if (const toml::table* ct = top.table("calibrate")) read_calibrate_table(ct, source, c);
  if (const toml::table* zt = top.table("sensitivity")) {
    c.sensitivity =
        parse_sensitivity(*zt, source, source + ", [sensitivity]", {"critical_time", "void_ratio", "piv_misfit"},
                          schema(), sinkhole_fields().unknown_phrase());
    for (const auto& p : c.sensitivity.parameters)
      for (const auto& f : c.fit) {
        bool fitted = f.range.name == p.name;
        for (const auto& a : f.also) fitted |= a == p.name;
        if (fitted && !std::isnan(c.target_void_ratio))
          top.fail("sensitivity", "'" + p.name +
                                      "' is fitted by [packing] to the target void ratio; remove the target "
                                      "(or the [[packing.parameter]]) to vary it");
      }
  }
  c.realisations.seeds = {c.spec.seed};
  if (const toml::table* et = top.table("evaluation")) {
    io::Reader r(*et, source + ", [evaluation]");
    c.realisations = io::read_realisations(r, c.realisations, c.spec.seed, sinkhole_summary_measurements());
    r.finish();
  }
  if (const toml::table* ot = top.table("output")) {
    io::Reader r(*ot, source + ", [output]");
    c.directory = r.string("directory", c.directory);
    c.checkpoint_interval = r.number("checkpoint_interval", c.checkpoint_interval, 0.0, 1e9);
    r.finish();
  }
  top.finish();
  // validate the spec once now rather than after the first packing
  SinkholeSpec s = c.spec;
  for (const auto& p : c.fit) set_spec_field(s, p.range.name, p.range.initial);
  validate_spec(s);
  return c;
}

}  // namespace demcal::engine
