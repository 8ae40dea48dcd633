// SPDX-License-Identifier: GPL-3.0-or-later
// The inside of `demcal campaign` (engine/campaign.hpp): its config, its ensembles, the plan of
// each round of realisations, the wall-time log, and the report with the findings' verdicts.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "calib/ensemble.hpp"
#include "engine/sinkhole_case.hpp"

namespace demcal::engine {

struct CampaignConfig {
  std::string source, title = "The paper's findings with error bars", findings;
  std::string evaluation_toml;  // the [evaluation] table as TOML text (empty: each case's own)
  std::string calibration;      // the calibration's study file (empty: none)
  bool feed_mu_r = false;
  std::vector<std::string> cases, scaling;
  bool comparison = true;
  int threads = 1, slots = 0;
  std::string directory = "out/paper";
};

struct CampaignEnsemble {
  std::string part;  // "cases" or "scaling"
  std::string name;  // loose_dt1, or loose_dt1/S2 for a scaling factor
  SinkholeCase c;
  std::string dir;
};

// The campaign file, read and checked (InputError naming the file, table and key).
CampaignConfig read_campaign(const std::string& path);
// Every ensemble of the campaign (each case and scaling config read and checked), in the order the
// report lists them; mu_r not NaN: the cases run at that rolling friction, in folders of their own.
std::vector<CampaignEnsemble> campaign_ensembles(const CampaignConfig& c, const std::string& out, double mu_r = NAN);

struct RealisationTask {
  std::size_t ensemble = 0;
  std::uint64_t seed = 0;
  std::string dir;
  std::string reuse_from;  // the first realisation's folder, whose fit it starts from ("" for the first)
};

// How far an ensemble has come: its realisations that finished, in seed order up to the first that
// has not, and their values of the precision rule's measurement.
struct EnsembleProgress {
  std::size_t finished = 0;
  std::vector<double> values;
  calib::PrecisionState state = calib::PrecisionState::More;
  bool complete = false;  // nothing more to run
};
EnsembleProgress progress_of(const CampaignEnsemble& e);

// The next round: for each ensemble, its first realisation (alone until its packing is done, its
// packing_summary.toml written: the later ones re-use its fit), else the rest of its minimum, else while its precision
// rule says "more" as many as the rule predicts it needs from the values so far (calib::predicted_realisations; at
// least one more), a fixed list of seeds: all of them. Empty when every ensemble is complete.
std::vector<RealisationTask> plan_round(const std::vector<CampaignEnsemble>& all);

// The wall time of each part. With a log (rank 0's), each add is also appended to it at once, one
// row (invocation_utc, part, wall_s, realisations) stamped with this invocation's start, so that a
// killed campaign keeps the time of every realisation that finished: its realisations' elapsed time
// is added as each finishes (the time since the one before), the rest when the realisations end.
// The report sums the rows of every invocation. A row that cannot be appended (a full disk) is said
// on stderr and left out; the work goes on.
struct CampaignTimes {
  struct Part {
    std::string name;
    double wall_s = 0;
    int realisations = 0;
  };
  std::vector<Part> parts;
  std::string log;         // <out>/campaign_log.csv, or "" (a rank other than 0): nothing appended
  std::string invocation;  // this invocation's start, UTC, %FT%TZ
  void add(const std::string& part, double wall_s, int realisations);
  double wall_of(const std::string& part) const;  // this invocation's total of a part so far
};
// A log in <out> for the invocation starting now.
CampaignTimes campaign_times(const std::string& out);

struct CalibrationAnswer {
  double value = NAN, lo = NAN, hi = NAN;
  std::string estimator;
};
CalibrationAnswer read_calibration_answer(const std::string& dir);  // <dir>/result.toml, [fit]

// Every test of the findings file names a known form, rule, measure and case or scaling study of
// the campaign (InputError naming the finding and test otherwise): checked before anything runs.
void check_findings(const CampaignConfig& c, const std::vector<CampaignEnsemble>& all);

// REPORT.md, REPORT.pdf and verdicts.toml in out (engine/campaign_report.cpp); its cost table sums
// out/campaign_log.csv, to which CampaignTimes appended this invocation's parts.
void write_campaign_report(const CampaignConfig& c, const std::vector<CampaignEnsemble>& all, const std::string& out,
                           double fed_mu_r);

}  // namespace demcal::engine
