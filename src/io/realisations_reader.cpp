// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/realisations_reader.hpp"

#include <algorithm>
#include <limits>
#include <set>

namespace demcal::io {

namespace {

calib::PrecisionRule read_precision(const toml::table& t, const std::string& where,
                                    const std::vector<std::string>& measurements) {
  Reader p(t, where);
  calib::PrecisionRule rule;
  rule.measurement = p.string("measurement");
  if (std::find(measurements.begin(), measurements.end(), rule.measurement) == measurements.end()) {
    std::string known;
    for (const auto& m : measurements) known += (known.empty() ? "" : ", ") + m;
    p.fail("measurement", "'" + rule.measurement + "' is not a measurement of this study (known: " + known + ")");
  }
  rule.relative_ci95 = p.number("relative_ci95", 0.10, 1e-6, 10.0);
  rule.min_realisations = static_cast<int>(p.integer("min_realisations", 3, 2, 10000));
  rule.max_realisations = static_cast<int>(p.integer("max_realisations", 12, 2, 10000));
  if (rule.max_realisations < rule.min_realisations)
    p.fail("max_realisations", "must be at least min_realisations (" + std::to_string(rule.min_realisations) + ")");
  p.finish();
  return rule;
}

}  // namespace

calib::Realisations read_realisations(Reader& r, const calib::Realisations& defaults, std::uint64_t first_seed,
                                      const std::vector<std::string>& measurements) {
  const bool seeds = r.has("seeds"), count = r.has("realisations"), precision = r.has("precision");
  if (seeds + count + precision > 1)
    r.fail(seeds ? "seeds" : "realisations", "give one of seeds, realisations and precision, not several");
  calib::Realisations out = defaults;
  if (seeds) {
    out.seeds.clear();
    out.precision.reset();
    for (long long s : r.integers("seeds", 0, std::numeric_limits<long long>::max()))
      out.seeds.push_back(static_cast<std::uint64_t>(s));
    if (out.seeds.empty()) r.fail("seeds", "list at least one seed");
    if (std::set<std::uint64_t>(out.seeds.begin(), out.seeds.end()).size() != out.seeds.size())
      r.fail("seeds", "seeds must differ (each is one random packing; [1, 1] ran the same pile twice)");
  } else if (count) {
    out.precision.reset();
    out.seeds = calib::consecutive_seeds(first_seed, static_cast<int>(r.integer("realisations", 1, 1, 10000)));
  } else if (precision) {
    const toml::table* t = r.table("precision");
    if (!t) r.fail("precision", "expected a table: { measurement = \"...\", relative_ci95 = 0.10, ... }");
    out.precision = read_precision(*t, r.where() + " precision", measurements);
    out.seeds = calib::consecutive_seeds(first_seed, out.precision->max_realisations);
  }
  return out;
}

}  // namespace demcal::io
