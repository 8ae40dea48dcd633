// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal sinkhole-report DIR... -o OUT`: the six-case comparison of the sinkhole study from the
// outputs of `demcal run <case>` (summary.toml + series.csv of each): z/D_t against T = t/T_c per
// density (the paper's Figs. 10 and 11; T in [0, 1.5] shown), the strong-contact percentage against T, one panel per
// case (Fig. 16a), lost mass against time, and a Markdown table of void ratios, particle counts, T_c, stage times, wall
// times and drainage speed.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <toml++/toml.h>

#include "engine/report.hpp"
#include "engine/runner.hpp"
#include "engine/case_outputs.hpp"
#include "core/error.hpp"
#include "io/plot.hpp"
#include "core/replaced_file.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

std::string fmt(double v, const char* f) {
  if (std::isnan(v)) return "not reached";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

int run_case_report(const SinkholeReportOptions& o) {
  std::vector<SinkholeOutputs> cases;
  for (const auto& d : o.dirs) cases.push_back(load_sinkhole_outputs(d));
  fs::create_directories(o.out_dir);
  std::map<std::string, io::LinePlot> zplots;
  io::LinePlot strong{
      "Strong contacts (F_n > 2 x mean) against normalised time", "T = t / T_c", "strong contacts (%)", {}, {}};
  strong.x_min = 0, strong.x_max = io::kNormalisedTimeWindow;
  io::LinePlot lost{"Mass lost through the gate", "t (ms)", "lost mass (g)", {}, {}};
  std::ostringstream md;
  md << "| case | D_t/B | target e | e core | e whole layer | fit | particles | T_c (ms) | stage 2 (ms) | stage 4 (ms) "
        "| "
        "lost grains | packing+fit wall | drain wall | drain particle-steps/s "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SinkholeOutputs& c : cases) {
    const double Dt = c.num("soil_height_m"), B = c.num("gate_width_m"), Tc = c.num("critical_time_s");
    const std::string density = c.name.substr(0, c.name.find('_'));
    char label[64];
    std::snprintf(label, sizeof label, "D_t/B = %.0f", Dt / B);
    auto& zp = zplots[density];
    zp.title = density + ": height z of the 1.2 mm settlement zone above the gate";
    zp.xlabel = "T = t / T_c", zp.ylabel = "z / D_t";
    zp.x_min = 0, zp.x_max = io::kNormalisedTimeWindow;
    io::PlotSeries z{label, {}, {}, {}, true, false}, st{c.name, {}, {}, {}, true, false},
        lm{c.name, {}, {}, {}, true, false};
    for (std::size_t r = 0; r < c.rows.size(); ++r) {
      const double t = c.col(r, "t_s");
      if (!std::isnan(Tc)) {
        z.x.push_back(t / Tc), z.y.push_back(c.col(r, "z_whole_over_Dt"));
        st.x.push_back(t / Tc), st.y.push_back(c.col(r, "strong_percent"));
      }
      lm.x.push_back(1e3 * t), lm.y.push_back(1e3 * c.col(r, "lost_mass_kg"));
    }
    zp.series.push_back(z), strong.series.push_back(st), lost.series.push_back(lm);
    const bool fitted = c.summary["fit_reached"].is_boolean();
    md << "| " << c.name << " | " << fmt(Dt / B, "%.0f") << " | "
       << (c.summary["target_void_ratio"] ? fmt(c.num("target_void_ratio"), "%.3f") : "-") << " | "
       << fmt(c.num("void_ratio_core"), "%.3f") << " | " << fmt(c.num("void_ratio_whole_layer"), "%.3f") << " | "
       << (fitted ? (c.summary["fit_reached"].value_or(false) ? "reached" : "**not reached**") + std::string(", ") +
                        fmt(c.summary["fit_evaluations"].value_or(0.0), "%.0f") +
                        " evaluations, prep mu = " + fmt(c.num("prep_friction"), "%.3f")
                  : "-")
       << " | " << fmt(c.num("particles"), "%.0f") << " | " << fmt(1e3 * Tc, "%.1f") << " | "
       << fmt(1e3 * c.num("stage2_s"), "%.1f") << " | " << fmt(1e3 * c.num("stage4_s"), "%.0f") << " | "
       << fmt(c.num("lost_particles"), "%.0f") << " | "
       << fmt(((c.summary["fit_wall_s"] ? c.num("fit_wall_s") : 0.0) +
               (c.summary["packing_reused"].value_or(false) ? 0.0 : c.num("packing_wall_s"))) /
                  60,
              "%.1f min")
       << " | " << fmt(c.num("drain_wall_s") / 60, "%.1f min") << " | "
       << fmt(c.num("drain_particle_steps_per_s") / 1e6, "%.1f M") << " |\n";
  }
  for (auto& [density, p] : zplots)
    io::write_png((fs::path(o.out_dir) / ("z_over_Dt_" + density + ".png")).string(), p);
  {  // one panel per case: six noisy series in one frame hide each other
    std::vector<io::LinePlot> panels;
    for (std::size_t k = 0; k < strong.series.size(); ++k) {
      io::LinePlot q = strong;
      q.title = "strong contacts (F_n > 2 x mean): " + strong.series[k].label;
      q.series = {strong.series[k]};
      q.series[0].label.clear();
      q.width = 600, q.height = 420;
      panels.push_back(std::move(q));
    }
    if (!panels.empty()) io::write_panels_png((fs::path(o.out_dir) / "strong_contacts.png").string(), panels, 3);
  }
  io::write_png((fs::path(o.out_dir) / "lost_mass.png").string(), lost);
  replace_file(fs::path(o.out_dir) / "cases.md", md.str());
  report::printf("%s", md.str().c_str());
  report::printf("wrote %s: cases.md, z_over_Dt_<density>.png, strong_contacts.png, lost_mass.png\n",
                 o.out_dir.c_str());
  return 0;
}

}  // namespace demcal::engine
