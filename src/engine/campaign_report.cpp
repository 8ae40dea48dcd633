// SPDX-License-Identifier: GPL-3.0-or-later
// The campaign's report (engine/campaign_plan.hpp): the findings of findings.toml evaluated on
// the ensembles, with the cases, the scaling, the calibration and the cost.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/replaced_file.hpp"
#include "engine/batch_study.hpp"
#include "engine/campaign_plan.hpp"
#include "engine/case_ensemble.hpp"
#include "engine/case_measures.hpp"
#include "io/csv_table.hpp"
#include "io/plot.hpp"
#include "io/report_doc.hpp"
#include "io/toml_reader.hpp"
#include "version.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

namespace {

std::string f(double v, const char* fmt = "%.3g") {
  if (std::isnan(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}
std::string with_ci(const calib::Estimate& e, const char* fmt = "%.3g", double scale = 1.0) {
  if (e.n == 0 || std::isnan(e.mean)) return "-";
  if (std::isnan(e.lo)) return f(scale * e.mean, fmt);
  return f(scale * e.mean, fmt) + " [" + f(scale * e.lo, fmt) + ", " + f(scale * e.hi, fmt) + "]";
}

// One verdict of a finding: the quantity's estimate against the finding's rule.
struct Test {
  std::string label, form, measure, a, b, kind;
  double factor = NAN, null = NAN, lo = NAN, hi = NAN;
};
struct Finding {
  std::string id, section, statement, quantity, needs;
  std::vector<Test> tests;
};

std::vector<Finding> read_findings(const std::string& path) {
  const toml::table root = io::parse_toml(io::read_config_file(path), path);
  std::vector<Finding> out;
  const toml::array* arr = root["finding"].as_array();
  if (!arr) throw InputError(path + ": no [[finding]] tables");
  for (const auto& n : *arr) {
    const toml::table& t = *n.as_table();
    Finding fd;
    fd.id = t["id"].value_or(std::string("?"));
    fd.section = t["section"].value_or(std::string());
    fd.statement = t["statement"].value_or(std::string());
    fd.quantity = t["quantity"].value_or(std::string());
    fd.needs = t["needs"].value_or(std::string());
    const std::string kind = t["kind"].value_or(std::string("greater"));
    if (const toml::array* ts = t["test"].as_array())
      for (const auto& tn : *ts) {
        const toml::table& x = *tn.as_table();
        Test q;
        q.label = x["label"].value_or(std::string());
        q.form = x["form"].value_or(std::string("ratio"));
        q.measure = x["measure"].value_or(std::string());
        q.a = x["a"].value_or(x["case"].value_or(std::string()));
        q.b = x["b"].value_or(std::string());
        q.factor = x["factor"].value_or(NAN);
        q.kind = x["kind"].value_or(kind);
        q.null = x["null"].value_or(t["null"].value_or(NAN));
        q.lo = x["lo"].value_or(t["lo"].value_or(NAN)), q.hi = x["hi"].value_or(t["hi"].value_or(NAN));
        fd.tests.push_back(q);
      }
    out.push_back(std::move(fd));
  }
  return out;
}

}  // namespace

void check_findings(const CampaignConfig& c, const std::vector<CampaignEnsemble>& all) {
  std::vector<std::string> known = sinkhole_summary_measurements();
  for (const auto& n : series_measure_names()) known.push_back(n);
  for (const char* k :
       {"lost_mass_kg_at_tc", "surface_settlement_mm_at_tc", "z_whole_over_Dt_at_tc", "z_front_over_Dt_at_tc"})
    known.push_back(k);
  for (const auto& [k, v] : field_measures(experiments::SinkholeSpec{}, {}, NAN)) known.push_back(k);
  auto has = [&](const std::string& part, const std::string& name) {
    for (const auto& e : all)
      if (e.part == part && (e.name == name || e.name.rfind(name + "/", 0) == 0)) return true;
    return false;
  };
  for (const Finding& fd : read_findings(c.findings))
    for (const Test& t : fd.tests) {
      const std::string where = c.findings + ", finding " + fd.id + ", test '" + t.label + "': ";
      const bool scaling = t.form == "scaling_tc_ratio" || t.form == "scaling_nrmse";
      if (!scaling && t.form != "ratio" && t.form != "mean")
        throw InputError(where + "form '" + t.form + "': expected ratio, mean, scaling_tc_ratio or scaling_nrmse");
      if (t.kind != "greater" && t.kind != "less" && t.kind != "equivalence")
        throw InputError(where + "kind '" + t.kind + "': expected greater, less or equivalence");
      if (t.kind == "equivalence" ? !(t.lo < t.hi) : std::isnan(t.null))
        throw InputError(where + (t.kind == "equivalence" ? "needs lo < hi" : "needs a null value"));
      if (!scaling && std::find(known.begin(), known.end(), t.measure) == known.end())
        throw InputError(where + "measure '" + t.measure + "' is not one a realisation gives");
      for (const std::string* k : {&t.a, &t.b})
        if (!(k == &t.b && k->empty()) && !has(scaling ? "scaling" : "cases", *k))
          throw InputError(where + "'" + *k + "' is not a " + (scaling ? "scaling study" : "case") + " of " + c.source);
      if (t.form == "ratio" && t.b.empty()) throw InputError(where + "a ratio needs a and b");
    }
}

namespace {

// "supported", "contradicted", "not resolved", or "not measured" (no interval).
std::string verdict(const Test& t, const calib::Estimate& e) {
  if (e.n < 2 || std::isnan(e.lo) || std::isnan(e.hi)) return "not measured";
  if (t.kind == "equivalence") {
    if (e.lo >= t.lo && e.hi <= t.hi) return "supported";
    if (e.hi < t.lo || e.lo > t.hi) return "contradicted";
    return "not resolved";
  }
  const bool greater = t.kind == "greater";
  if (greater ? e.lo > t.null : e.hi < t.null) return "supported";
  if (greater ? e.hi < t.null : e.lo > t.null) return "contradicted";
  return "not resolved";
}

class Ensembles {
 public:
  explicit Ensembles(const std::vector<CampaignEnsemble>& all) {
    for (const auto& e : all) {
      if (e.part == "cases" && is_ensemble_dir(e.dir)) cases_.emplace(e.name, load_ensemble_outputs(e.dir));
      if (e.part == "scaling") scaling_[e.name.substr(0, e.name.find('/'))] = fs::path(e.dir).parent_path();
    }
  }
  const EnsembleOutputs* find(const std::string& name) const {
    const auto it = cases_.find(name);
    return it == cases_.end() ? nullptr : &it->second;
  }
  calib::Estimate estimate(const Test& t) const {
    if (t.form == "scaling_tc_ratio" || t.form == "scaling_nrmse") return scaling(t);
    const EnsembleOutputs* a = find(t.a);
    if (!a) return {};
    if (t.form == "mean") return a->estimate(t.measure);
    const EnsembleOutputs* b = find(t.b);
    return b ? calib::ratio(a->estimate(t.measure), b->estimate(t.measure)) : calib::Estimate{};
  }
  const std::map<std::string, EnsembleOutputs>& cases() const { return cases_; }

 private:
  calib::Estimate scaling(const Test& t) const {
    const auto it = scaling_.find(t.a);
    const fs::path csv = it == scaling_.end() ? fs::path() : fs::path(it->second) / "scaling.csv";
    if (csv.empty() || !fs::exists(csv)) return {};
    const io::CsvTable tab = io::read_csv_table(csv.string());
    const bool tc = t.form == "scaling_tc_ratio";
    for (std::size_t r = 0; r < tab.rows.size(); ++r) {
      if (tab.at(r, "scale") != t.factor) continue;
      calib::Estimate e;
      e.n = static_cast<int>(tab.at(r, "realisations"));
      e.mean = tab.at(r, tc ? "tc_ratio" : "nrmse_w_tc");
      e.lo = tab.at(r, tc ? "tc_ratio_lo" : "nrmse_lo"), e.hi = tab.at(r, tc ? "tc_ratio_hi" : "nrmse_hi");
      e.standard_error = tab.at(r, tc ? "tc_ratio_se" : "nrmse_se");
      return e;
    }
    return {};
  }
  std::map<std::string, EnsembleOutputs> cases_;
  std::map<std::string, std::string> scaling_;
};

// The verdict table; also the rows of verdicts.toml.
void verdicts(io::ReportDoc& doc, const std::vector<Finding>& findings, const Ensembles& ens, std::ostream& toml) {
  std::vector<std::vector<std::string>> rows;
  std::map<std::string, int> count;
  for (const Finding& fd : findings) {
    if (fd.tests.empty()) {
      rows.push_back({fd.id, fd.statement, "-", "-", "not measured (no test written)"});
      ++count["not measured"];
    }
    for (const Test& t : fd.tests) {
      const calib::Estimate e = ens.estimate(t);
      const std::string v = verdict(t, e);
      ++count[v];
      const std::string rule = t.kind == "equivalence" ? "in [" + f(t.lo) + ", " + f(t.hi) + "]"
                                                       : (t.kind == "greater" ? "> " : "< ") + f(t.null);
      const std::string what = t.form == "scaling_tc_ratio" ? "T_c(S) / T_c(S = 3)"
                               : t.form == "scaling_nrmse"  ? "NRMSE of w at T_c against S = 3"
                                                            : (t.form == "mean" ? "mean " : "") + t.measure;
      rows.push_back({fd.id, fd.statement, t.label + ": " + what + (t.b.empty() ? "" : " " + t.a + " / " + t.b),
                      with_ci(e, "%.3g") + " (n " + std::to_string(e.n) + ")", rule + ": " + v});
      toml << "\n[[verdict]]\nfinding = \"" << fd.id << "\"\nlabel = \"" << t.label << "\"\nform = \"" << t.form
           << "\"\nmeasure = \"" << t.measure << "\"\nn = " << e.n << "\nestimate = " << io::exact(e.mean)
           << "\nci95 = [" << io::exact(e.lo) << ", " << io::exact(e.hi) << "]\nverdict = \"" << v << "\"\n";
    }
  }
  std::string tally;
  for (const auto& [k, n] : count) tally += (tally.empty() ? "" : ", ") + std::to_string(n) + " " + k;
  doc.heading("The paper's findings: verdicts", 2);
  doc.paragraph(
      "Each finding of experiments/paper/findings.toml (written down before the ensembles ran) with the "
      "quantity demcal uses for it, its mean and 95 % interval over the realisations (a ratio of two cases' "
      "means by the delta method), and the verdict of its rule: supported where the interval lies on the "
      "finding's side, contradicted where it lies wholly on the other, not resolved where it holds both. " +
      tally + ".");
  doc.table({"id", "finding", "quantity", "value [95 %]", "rule: verdict"}, rows);
}

// The cases' table, in the report and alone as <out>/cases.md (results/sinkhole_trapdoor/cases.md).
void case_table(io::ReportDoc& doc, const std::vector<CampaignEnsemble>& all, const Ensembles& ens,
                const std::string& out, const std::string& source) {
  std::vector<std::vector<std::string>> rows;
  for (const CampaignEnsemble& e : all) {
    if (e.part != "cases") continue;
    const EnsembleProgress p = progress_of(e);
    const EnsembleOutputs* o = ens.find(e.name);
    const std::string rule = !p.complete                   ? "not complete"
                             : !e.c.realisations.precision ? "all of its seeds"
                                                           : calib::precision_state_name(p.state);
    if (!o) {
      rows.push_back({e.name, std::to_string(p.finished) + " (" + rule + ")"});
      continue;
    }
    auto est = [&](const char* m) { return o->estimate(m); };
    rows.push_back({e.name, std::to_string(o->runs.size()) + " (" + rule + ")",
                    with_ci(est("critical_time_s"), "%.1f", 1e3), with_ci(est("stage2_s"), "%.1f", 1e3),
                    with_ci(est("stage4_s"), "%.0f", 1e3), with_ci(est("void_ratio_core"), "%.3f"),
                    with_ci(est("void_ratio_whole_layer"), "%.3f"), with_ci(est("lost_mass_kg_at_tc"), "%.2f", 1e3),
                    with_ci(est("max_w_mm_at_tc"), "%.2f"), with_ci(est("max_w_mm_at_T1_5"), "%.2f"),
                    with_ci(est("surface_width_mm_at_tc"), "%.0f")});
  }
  const std::string text =
      "Mean and 95 % interval of the mean (Student t) over the realisations: independent packings, each fitted "
      "to the case's void ratio, and their drainages. The realisations ran until the interval of T_c was within "
      "the campaign's precision rule (reached) or its cap (capped). Void ratios of the core and of the whole "
      "layer; lost mass at T_c (g); largest settlement of the whole-thickness field at T = 1 and 1.5 (mm); the "
      "settled zone's width at the surface at T_c (mm). Each realisation's values: cases/<case>/ensemble.md.";
  const std::vector<std::string> header = {"case",           "realisations",     "T_c (ms)",          "stage 2 (ms)",
                                           "stage 4 (ms)",   "e core",           "e layer",           "lost at T_c (g)",
                                           "max w T=1 (mm)", "max w T=1.5 (mm)", "surface width (mm)"};
  doc.heading("The cases as ensembles", 2);
  doc.paragraph(text);
  doc.table(header, rows);
  io::ReportDoc alone;
  alone.heading("The sinkhole cases as ensembles");
  alone.paragraph("Made by `demcal campaign " + source + "` (demcal " + DEMCAL_VERSION + "). " + text);
  alone.table(header, rows);
  replace_file((fs::path(out) / "cases.md").string(), io::report_markdown(alone));
}

// A realisation's own wall time, its preparation (the packing and its fit) and its drainage. Its
// total_wall_s counts the last invocation only: one resumed from its kept packing or a drainage
// checkpoint counted the packing as nothing, so the preparation is the larger of the fit's time and
// the packing's own (made_seconds, kept with the packing wherever it was made).
struct RealisationCost {
  double preparation = 0, drainage = 0;
  double total() const { return preparation + drainage; }
};
RealisationCost realisation_cost(const SinkholeOutputs& r) {
  auto num = [&](const char* k) { return std::isfinite(r.num_or_nan(k)) ? r.num_or_nan(k) : 0.0; };
  return {std::max(num("fit_wall_s"), num("packing_wall_s")), num("drain_wall_s")};
}

// Each realisation of each case: its seed, void ratios, fit and T_c (issue 27: each one's void ratio).
void realisation_table(io::ReportDoc& doc, const Ensembles& ens) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& [name, e] : ens.cases())
    for (std::size_t k = 0; k < e.runs.size(); ++k) {
      const SinkholeOutputs& r = e.runs[k];
      rows.push_back({name, std::to_string(e.seeds[k]), f(r.num_or_nan("void_ratio_core"), "%.4f"),
                      f(r.num_or_nan("void_ratio_whole_layer"), "%.4f"),
                      f(r.num_or_nan("fitted_prep_friction"), "%.4f"), f(r.num_or_nan("fit_evaluations"), "%g"),
                      f(1e3 * r.num_or_nan("critical_time_s"), "%.2f"), hms(realisation_cost(r).total())});
    }
  if (rows.empty()) return;
  doc.heading("Each realisation", 3);
  doc.paragraph(
      "Every realisation's void ratio (the core and the whole layer), its fitted preparation friction and "
      "the packings its fit built (a later realisation starts where the first one ended: 1 where it "
      "landed within the tolerance), its T_c and its wall time.");
  doc.table({"case", "seed", "e core", "e layer", "prep friction", "fit packings", "T_c (ms)", "wall"}, rows);
}

// z/D_t and the strong-contact share of the three depths of one density, mean and band.
void comparison_pictures(io::ReportDoc& doc, const Ensembles& ens, const std::string& out) {
  fs::create_directories(fs::path(out) / "pictures");
  const std::vector<double> grid = calib::uniform_grid(0.0, io::kNormalisedTimeWindow, 151);
  for (const char* density : {"loose", "dense"})
    for (const auto& [column, what] : std::vector<std::pair<std::string, std::string>>{
             {"z_whole_over_Dt", "z / D_t"},
             {"strong_percent", "strong contacts (%)"},
             {"strong_percent_gate_zone", "strong contacts above the gate (%)"},
             {"lost_mass_kg", "lost mass (g)"}}) {
      const double scale = column == "lost_mass_kg" ? 1e3 : 1.0;
      io::LinePlot p{
          std::string(density) + ": " + what + " against T, mean and 95 % band", "T = t / T_c", what, {}, {}};
      p.x_min = 0, p.x_max = io::kNormalisedTimeWindow;
      int colour = 0;
      for (const auto& [name, e] : ens.cases()) {
        if (name.rfind(density, 0) != 0) continue;
        const calib::Band b = series_band(e.runs, column, grid, scale);
        const std::string label = name + " (" + std::to_string(e.runs.size()) + ")";
        p.series.push_back({label, b.x, b.mean, {}, true, false, colour});
        p.series.push_back({"", b.x, b.lo, {}, true, false, colour, true});
        p.series.push_back({"", b.x, b.hi, {}, true, false, colour, true});
        ++colour;
      }
      if (colour == 0) continue;
      const std::string file = "pictures/" + std::string(density) + "_" + column + ".png";
      io::write_png((fs::path(out) / file).string(), p);
      doc.picture(file, std::string(density) + ": " + what +
                            " of each D_t/B, the mean of its realisations (solid) "
                            "and the 95 % band of the mean (dashed).");
    }
}

void scaling_section(io::ReportDoc& doc, const std::vector<CampaignEnsemble>& all) {
  std::map<std::string, std::string> studies;
  for (const auto& e : all)
    if (e.part == "scaling") studies[e.name.substr(0, e.name.find('/'))] = fs::path(e.dir).parent_path();
  if (studies.empty()) return;
  doc.heading("Particle scaling", 2);
  doc.paragraph(
      "Each S an ensemble under the same rule; T_c / T_c(S = 3) by the delta method, the NRMSE of w at "
      "T_c over the pairs of realisations (scaling/<case>/scaling.md has the realisation floor).");
  std::vector<std::vector<std::string>> rows;
  for (const auto& [name, dir] : studies) {
    const fs::path csv = fs::path(dir) / "scaling.csv";
    if (!fs::exists(csv)) {
      rows.push_back({name, "not finished"});
      continue;
    }
    const io::CsvTable t = io::read_csv_table(csv.string());
    for (std::size_t r = 0; r < t.rows.size(); ++r)
      rows.push_back({name, f(t.at(r, "scale"), "%g"), f(t.at(r, "realisations"), "%g"),
                      f(1e3 * t.at(r, "critical_time_s"), "%.1f") + " [" +
                          f(1e3 * t.at(r, "critical_time_lo_s"), "%.1f") + ", " +
                          f(1e3 * t.at(r, "critical_time_hi_s"), "%.1f") + "]",
                      f(t.at(r, "tc_ratio"), "%.3f") + " [" + f(t.at(r, "tc_ratio_lo"), "%.3f") + ", " +
                          f(t.at(r, "tc_ratio_hi"), "%.3f") + "]",
                      f(t.at(r, "nrmse_w_tc"), "%.3f") + " [" + f(t.at(r, "nrmse_lo"), "%.3f") + ", " +
                          f(t.at(r, "nrmse_hi"), "%.3f") + "]"});
  }
  doc.table({"case", "S", "realisations", "T_c (ms)", "T_c / T_c(S=3)", "NRMSE of w at T_c"}, rows);
}

// Each ensemble's finished realisations and their own wall times (realisation_cost), one row each;
// `slot` gets each part's total.
std::vector<std::vector<std::string>> ensemble_costs(const std::vector<CampaignEnsemble>& all,
                                                     std::map<std::string, double>& slot) {
  std::vector<std::vector<std::string>> rows;
  for (const CampaignEnsemble& e : all) {
    double total = 0, drain = 0;
    int n = 0;
    for (std::uint64_t s : e.c.realisations.seeds) {
      const fs::path d = fs::path(e.dir) / seed_folder(s);
      if (!fs::exists(d / "summary.toml")) continue;
      const RealisationCost w = realisation_cost(load_sinkhole_outputs(d.string()));
      total += w.total(), drain += w.drainage, ++n;
    }
    slot[e.part] += total;
    if (n > 0) rows.push_back({e.name, std::to_string(n), hms(total - drain), hms(drain), hms(total), hms(total / n)});
  }
  return rows;
}

// The cost: each part's wall time in this invocation and in every earlier one (campaign_log.csv),
// and the realisations' own wall times (packing, fit, drainage) summed.
void cost_section(io::ReportDoc& doc, const std::vector<CampaignEnsemble>& all, const std::string& out) {
  const fs::path log = fs::path(out) / "campaign_log.csv";
  if (!fs::exists(log)) return;
  std::map<std::string, std::pair<double, int>> total;
  std::vector<std::string> order;
  const io::CsvTable t = io::read_csv_table(log.string());
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::string& part = t.text[r][1];
    if (!total.count(part)) order.push_back(part);
    total[part].first += t.rows[r][2], total[part].second += static_cast<int>(t.rows[r][3]);
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : order) rows.push_back({p, hms(total[p].first), std::to_string(total[p].second)});
  std::map<std::string, double> slot;  // the realisations' own wall times by part
  const std::vector<std::vector<std::string>> by_ensemble = ensemble_costs(all, slot);
  for (const auto& [part, w] : slot) rows.push_back({part + ": the realisations' own wall time, summed", hms(w), "-"});
  doc.heading("Cost", 2);
  doc.paragraph(
      "Wall time of each part summed over every invocation of the campaign (campaign_log.csv; a resumed "
      "campaign adds its own; a killed one counts up to its last finished realisation, the work then in "
      "flight is not counted), on this machine; the realisations' own wall times summed (each ran on " +
      std::string("its slot: several run at once, so their sum exceeds the elapsed time)."));
  doc.table({"part", "wall time", "realisations run"}, rows);
  doc.paragraph(
      "Each ensemble's realisations, their own wall times (one slot each): the preparation (the packing "
      "and its fit; the later realisations start from the first one's fitted value) and the drainage, "
      "summed and per realisation.");
  doc.table({"ensemble", "realisations", "preparation", "drainage", "total", "per realisation"}, by_ensemble);
}

}  // namespace

void write_campaign_report(const CampaignConfig& c, const std::vector<CampaignEnsemble>& all, const std::string& out,
                           double fed_mu_r) {
  const Ensembles ens(all);
  io::ReportDoc doc;
  doc.heading(c.title);
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%F", std::gmtime(&now));
  std::size_t complete = 0;
  for (const auto& e : all) complete += progress_of(e).complete;
  doc.paragraph("**" + std::to_string(complete) + " of the " + std::to_string(all.size()) +
                " ensembles are complete**" +
                (complete == all.size() ? "." : ": the others' findings say \"not measured\" until they are."));
  doc.paragraph("Made by `demcal campaign " + c.source + "` (demcal " + DEMCAL_VERSION + ", " + when +
                "). Findings: " + c.findings + ". Rolling friction of the cases: " +
                (std::isnan(fed_mu_r) ? std::string("Table 2's (each case file's own)")
                                      : "the calibrated " + f(fed_mu_r, "%.4f")) +
                ".");
  if (!c.calibration.empty()) {
    const CalibrationAnswer a = read_calibration_answer((fs::path(out) / "calibration").string());
    doc.heading("The angle-of-repose calibration", 2);
    doc.paragraph(std::isnan(a.value) ? c.calibration + ": not run yet (no calibration/result.toml)."
                                      : c.calibration + ": rolling friction " + f(a.value, "%.4f") +
                                            ", 95 % interval [" + f(a.lo, "%.4f") + ", " + f(a.hi, "%.4f") +
                                            "] (estimator " + a.estimator + "; calibration/result.toml).");
  }
  std::ostringstream vt;
  vt << "# demcal " << DEMCAL_VERSION << " campaign " << c.source
     << ": each finding's test, its estimate and verdict\n";
  verdicts(doc, read_findings(c.findings), ens, vt);
  case_table(doc, all, ens, out, c.source);
  realisation_table(doc, ens);
  if (c.comparison) comparison_pictures(doc, ens, out);
  scaling_section(doc, all);
  cost_section(doc, all, out);
  replace_file((fs::path(out) / "verdicts.toml").string(), vt.str());
  replace_file((fs::path(out) / "REPORT.md").string(), io::report_markdown(doc));
  io::write_report_pdf(doc, out, (fs::path(out) / "REPORT.pdf").string());
}

}  // namespace demcal::engine
