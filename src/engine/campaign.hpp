// SPDX-License-Identifier: GPL-3.0-or-later
// `demcal campaign <campaign.toml>`: every study of the paper in one resumable command (issue 27):
// the angle-of-repose calibration, the six sinkhole cases as ensembles, the particle-scaling
// ensembles, the cases' fields compared, then the paper's findings (findings.toml) each with its
// quantity, 95 % interval and verdict, in REPORT.md and REPORT.pdf.
//
//   [campaign]     title, findings = "findings.toml" (relative to this file),
//                  threads_per_realisation = 1, slots = 0 (calib/batch.hpp: 0 = cores / threads)
//   [evaluation]   the realisations of every case and of every scaling factor
//                  (io/realisations_reader.hpp), e.g. precision = { measurement =
//                  "critical_time_s", relative_ci95 = 0.10, min_realisations = 5,
//                  max_realisations = 12 }; seeds start at each case's [sinkhole] seed
//   [calibration]  config = "...calibrate_mu_r.toml" (optional), feed_mu_r = false (true: the cases
//                  and the scaling run at the calibrated rolling friction, in folders of their own)
//   [cases]        configs = [case files]: each an ensemble in <dir>/cases/<name>/
//   [scaling]      configs = [scaling files]: each factor an ensemble in <dir>/scaling/<name>/S<S>/
//   [comparison]   enabled = true: the cases' series and fields side by side (demcal report)
//   [output]       directory = "out/paper"
//
// How it runs: the realisations of every ensemble are tasks; what may run next is planned from
// what has finished: each ensemble's first realisation (its packing fit is re-used by the others,
// engine/sinkhole_case.hpp reuse_fit), then the rest of its minimum, then one more while its
// precision rule says "more", until every rule is reached or capped. In one process the slots
// (its cores / threads_per_realisation) take the next allowed task the moment one is free; under
// mpirun the tasks go round by round through calib/batch.hpp (every rank must see the same output
// folder). A realisation's numbers do not depend on where or when it ran. A
// realisation that finished is never run again (its summary.toml is read back); one that was
// killed resumes from its checkpoints. Then each ensemble's tables and pictures, the scaling
// tables, the comparison, and the report: <dir>/REPORT.md, REPORT.pdf, campaign.toml (the verdicts
// and intervals as numbers), campaign_log.csv (the wall time of each part of every invocation).
#pragma once
#include <string>
#include <vector>

namespace demcal::engine {

struct CampaignOptions {
  std::string config;
  std::string out_dir;       // empty: [output].directory
  bool quiet = false;        // no per-realisation lines
  bool report_only = false;  // write the report from what has finished; run nothing
  // --shard K/N (a Slurm array task): only every N-th ensemble of the campaign, from the K-th (and
  // the calibration in shard 0); no report (a last `--report-only` writes it from them all)
  int shard = 0, shards = 1;
  // --only NAME,...: only these ensembles (a case by its name, a scaling study as scaling/<name>
  // with all its factors, or one factor as scaling/<name>/S2) and "calibration" if named; no
  // report. Empty: all.
  std::vector<std::string> only;
};

// "K/N" with 0 <= K < N <= 100000 into o.shard, o.shards; InputError otherwise.
void parse_shard(const std::string& text, CampaignOptions& o);

int run_campaign(const CampaignOptions& o);

}  // namespace demcal::engine
