// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/campaign_plan.hpp"

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <toml++/toml.h>

#include "core/error.hpp"
#include "engine/report.hpp"
#include "io/toml_reader.hpp"
#include "engine/case_ensemble.hpp"
#include "engine/case_outputs.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

EnsembleProgress progress_of(const CampaignEnsemble& e) {
  const calib::Realisations& R = e.c.realisations;
  EnsembleProgress p;
  for (std::uint64_t s : R.seeds) {
    const fs::path d = fs::path(e.dir) / seed_folder(s);
    if (!fs::exists(d / "summary.toml")) break;
    ++p.finished;
    if (R.precision) {  // the summary alone (a plan is made each time a slot frees: no series read)
      const toml::table t = io::parse_toml(io::read_config_file((d / "summary.toml").string()), d.string());
      p.values.push_back(t[R.precision->measurement].value_or(NAN));
    }
  }
  if (!R.precision) {
    p.complete = p.finished == R.seeds.size();
    p.state = p.complete ? calib::PrecisionState::Reached : calib::PrecisionState::More;
    return p;
  }
  if (p.finished >= R.first_batch()) p.state = calib::precision_state(p.values, *R.precision);
  p.complete = p.state != calib::PrecisionState::More || p.finished == R.seeds.size();
  return p;
}

std::vector<RealisationTask> plan_round(const std::vector<CampaignEnsemble>& all) {
  std::vector<RealisationTask> tasks;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const CampaignEnsemble& e = all[k];
    const calib::Realisations& R = e.c.realisations;
    const EnsembleProgress p = progress_of(e);
    if (p.complete) continue;
    // the first alone; then the rest of the minimum; past it, as many as the rule predicts it needs
    // (re-planned each time one finishes, so at most the slots' worth beyond what it turns out to need)
    std::size_t want = p.finished + 1;
    if (p.finished > 0 && p.finished < R.first_batch()) want = R.first_batch();
    if (R.precision && p.finished >= R.first_batch())
      want = std::max(want, calib::predicted_realisations(p.values, *R.precision));
    const std::string first = (fs::path(e.dir) / seed_folder(R.seeds.front())).string();
    // the later ones re-use the first's fit: they wait for its packing (packing_summary.toml), not
    // for its drainage
    const bool fit_known = !(e.c.reuse_fit && !e.c.fit.empty()) || fs::exists(fs::path(first) / "packing_summary.toml");
    if (p.finished == 0 && fit_known) want = R.first_batch();
    for (std::size_t q = p.finished; q < std::min(want, R.seeds.size()); ++q) {
      const std::string dir = (fs::path(e.dir) / seed_folder(R.seeds[q])).string();
      // one that finished after an earlier one was interrupted (a killed round) is not run again
      if (!fs::exists(fs::path(dir) / "summary.toml")) tasks.push_back({k, R.seeds[q], dir, q == 0 ? "" : first});
    }
  }
  return tasks;
}

void CampaignTimes::add(const std::string& part, double wall_s, int realisations) {
  bool known = false;
  for (Part& p : parts)
    if (p.name == part) p.wall_s += wall_s, p.realisations += realisations, known = true;
  if (!known) parts.push_back({part, wall_s, realisations});
  if (log.empty()) return;
  const bool fresh = !fs::exists(log);
  std::ofstream l(log, std::ios::app);
  if (fresh) l << "invocation_utc,part,wall_s,realisations\n";
  l << invocation << ',' << part << ',' << wall_s << ',' << realisations << '\n';
  if (!l.flush())
    report::eprintf("demcal: campaign: cannot append to %s (disk full?): its cost table misses %s, %g s\n", log.c_str(),
                    part.c_str(), wall_s);
}

double CampaignTimes::wall_of(const std::string& part) const {
  for (const Part& p : parts)
    if (p.name == part) return p.wall_s;
  return 0.0;
}

CampaignTimes campaign_times(const std::string& out) {
  CampaignTimes t;
  t.log = (fs::path(out) / "campaign_log.csv").string();
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%FT%TZ", std::gmtime(&now));
  t.invocation = when;
  return t;
}

CalibrationAnswer read_calibration_answer(const std::string& dir) {
  CalibrationAnswer a;
  const fs::path f = fs::path(dir) / "result.toml";
  if (!fs::exists(f)) return a;
  const toml::table t = io::parse_toml(io::read_config_file(f.string()), f.string());
  a.value = t["fit"]["rolling_friction"].value_or(NAN);
  a.lo = t["fit"]["rolling_friction_ci95"][0].value_or(NAN);
  a.hi = t["fit"]["rolling_friction_ci95"][1].value_or(NAN);
  a.estimator = t["fit"]["estimator"].value_or(std::string());
  return a;
}

}  // namespace demcal::engine
