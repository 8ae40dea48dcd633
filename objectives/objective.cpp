// SPDX-License-Identifier: GPL-3.0-or-later
#include "objectives/objective.hpp"

#include "core/stats.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "objectives/piv_field.hpp"

namespace demcal::objectives {

namespace {
double mean_of(const std::vector<double>& v) { return sample_stats(v).mean; }

// The per-frame misfit's settings (objectives/piv_field.hpp) an ensemble objective compares with.
PivFieldSettings field_settings(const PivEnsembleSettings& s) {
  PivFieldSettings ps;
  ps.both_components = s.both_components, ps.zncc_weights = s.zncc_weights;
  ps.frame_weights = s.frame_weights, ps.zone_edges = s.zone_edges, ps.zone_weights = s.zone_weights;
  return ps;
}
}  // namespace

// The standard error of the per-seed values that are numbers (core/stats.hpp); 0 below two.
double Objective::misfit_noise(const TermValue& v) const {
  std::vector<double> finite;
  for (double x : v.per_seed)
    if (std::isfinite(x)) finite.push_back(x);
  return sample_stats(finite).standard_error;
}

double MeasurementObjective::misfit_noise(const TermValue& v) const {
  const double e = Objective::misfit_noise(v);
  return (2 * std::fabs(v.mean - target_) * e + e * e) / (scale_ * scale_);
}

MeasurementObjective::MeasurementObjective(std::string measurement, double target, double scale)
    : measurement_(std::move(measurement)), target_(target), scale_(scale) {
  if (!std::isfinite(target_)) throw InputError("objective on " + measurement_ + ": the target must be a number");
  if (!(scale_ > 0)) throw InputError("objective on " + measurement_ + ": the scale must be > 0");
}

std::string MeasurementObjective::describe() const {
  std::ostringstream s;
  s << "((mean " << measurement_ << " - " << target_ << ") / " << scale_ << ")^2";
  return s.str();
}

TermValue MeasurementObjective::operator()(const std::vector<const measure::Measurements*>& seeds) const {
  if (seeds.empty()) throw InputError("objective on " + measurement_ + ": no seed to average");
  TermValue t;
  for (const auto* m : seeds) t.per_seed.push_back(m->scalar(measurement_));
  t.mean = mean_of(t.per_seed);
  const double r = (t.mean - target_) / scale_;
  t.misfit = r * r;
  for (double m : t.per_seed) t.per_seed_misfit.push_back(((m - target_) / scale_) * ((m - target_) / scale_));
  if (!std::isfinite(t.misfit)) throw InputError("objective on " + measurement_ + ": the measurement is not finite");
  return t;
}

PivEnsembleObjective::PivEnsembleObjective(PivEnsembleSettings s) : s_(std::move(s)) {
  if (s_.measured.empty()) throw InputError("piv_field objective: no measured field");
  if (s_.measured.size() != s_.times.size())
    throw InputError("piv_field objective: " + std::to_string(s_.times.size()) + " times for " +
                     std::to_string(s_.measured.size()) + " measured fields");
  const PivFieldObjective check(s_.measured, field_settings(s_));  // weights and zones checked when read
}

std::string PivEnsembleObjective::describe() const {
  return "piv_field of the ensemble-mean DEM field over " + std::to_string(s_.times.size()) + " frames (" +
         (s_.both_components ? "both components" : "vertical component") + ")";
}

measure::FrameRequest PivEnsembleObjective::frames() const { return {s_.times, s_.measured, s_.window}; }

measure::DisplacementGrid ensemble_mean(const std::vector<const measure::DisplacementGrid*>& fields) {
  if (fields.empty()) throw InputError("ensemble mean of no field");
  measure::DisplacementGrid g = *fields.front();
  std::vector<int> n(g.u.size(), 0);
  std::fill(g.u.begin(), g.u.end(), 0.0);
  std::fill(g.w.begin(), g.w.end(), 0.0);
  for (const auto* f : fields) {
    if (f->u.size() != g.u.size()) throw InputError("ensemble mean: fields on different grids");
    for (std::size_t i = 0; i < g.u.size(); ++i)
      if (f->valid[i]) g.u[i] += f->u[i], g.w[i] += f->w[i], ++n[i];
  }
  for (std::size_t i = 0; i < g.u.size(); ++i) {
    g.valid[i] = n[i] > 0;
    if (n[i] > 0) g.u[i] /= n[i], g.w[i] /= n[i];
  }
  g.source = "ensemble mean of " + std::to_string(fields.size()) + " DEM fields";
  return g;
}

TermValue PivEnsembleObjective::operator()(const std::vector<const measure::Measurements*>& seeds) const {
  if (seeds.empty()) throw InputError("piv_field objective: no seed to average");
  const PivFieldObjective one(s_.measured, field_settings(s_));
  const std::vector<std::string> zones = zone_names(s_.zone_edges);
  auto part = [&](std::size_t frame, std::size_t zone) {
    return "frame" + std::to_string(frame + 1) + "." + zones[zone];
  };
  std::vector<measure::DisplacementGrid> mean;
  for (std::size_t k = 0; k < s_.times.size(); ++k) {
    std::vector<const measure::DisplacementGrid*> f;
    for (const auto* m : seeds) {
      if (m->frames.size() != s_.times.size())
        throw InputError("piv_field objective: a run gathered " + std::to_string(m->frames.size()) + " of " +
                         std::to_string(s_.times.size()) + " frames");
      f.push_back(&m->frames[k].grid);
    }
    mean.push_back(ensemble_mean(f));
  }
  TermValue t;
  for (const auto* m : seeds) {
    std::vector<measure::DisplacementGrid> own;
    for (const auto& fr : m->frames) own.push_back(fr.grid);
    const PivFieldMisfit mf = one(own);
    t.per_seed.push_back(mf.misfit);
    for (std::size_t f = 0; f < mf.zone_errors.size(); ++f)
      for (std::size_t z = 0; z < zones.size(); ++z) t.parts_per_seed[part(f, z)].push_back(mf.zone_errors[f][z]);
  }
  t.mean = mean_of(t.per_seed);
  t.per_seed_misfit = t.per_seed;
  const PivFieldMisfit ens = one(mean);
  t.misfit = ens.misfit;
  for (std::size_t f = 0; f < ens.zone_errors.size(); ++f)
    for (std::size_t z = 0; z < zones.size(); ++z) t.parts[part(f, z)] = ens.zone_errors[f][z];
  return t;
}

}  // namespace demcal::objectives
