// SPDX-License-Identifier: GPL-3.0-or-later
// Objective: misfit between a measured displacement field (demcal's PIV of lab images, or an
// imported GeoPIV-RG field) and the DEM field gathered on the same subset centres, at matched
// stages (e.g. the critical stage T_c, or a list of normalised times), over the nodes valid in
// both fields only:
//   per stage s:  e_s = sqrt( mean_n (w_dem - w_meas)^2 ) / max_n |w_meas|        (vertical only, default)
//             or  e_s = sqrt( mean_n |d_dem - d_meas|^2 ) / max_n |d_meas|         (both components)
//   misfit = mean_s e_s  +  tc_weight * ( (T_c,dem - T_c,meas) / T_c,meas )^2     (T_c term optional)
// Weighted (issue 16 item 4; with every weight 1 this is the formula above, to the last bit):
//   e_s = sqrt( sum_n v_z(n) dw_n^2 / sum_n v_z(n) ) / max_n |w_meas|,  misfit = sum_s W_s e_s / sum_s W_s
//   (with zncc_weights, v_z(n) becomes v_z(n) q_n, q_n = 1 / max(1 - ZNCC_n, 1e-3): a node is
//   weighted by the inverse variance of the measured displacement, which for a subset of given
//   texture grows as 1 - ZNCC (the image noise over the subset's contrast); the floor caps the
//   weight of a near-perfect match at 1000 times that of ZNCC = 0)
// with W_s the frame weights and v_z the weight of the zone z a node lies in: |x| < zone_edges[0]
// ("gate": the column above the gate, x = 0 at its centre), zone_edges[0] <= |x| < zone_edges[1]
// ("flanks"), beyond ("outside"). Beside the misfit, each frame's error per zone (the same RMSE
// over that zone's nodes, over the frame's max |w_meas|) says where the information is.
// Dimensionless. A stage with no node valid in both is an error (the fields do not overlap), so
// that a calibration never scores a candidate on an empty comparison.
#pragma once
#include <string>
#include <vector>

#include "measure/displacement_grid.hpp"

namespace demcal::objectives {

struct PivFieldSettings {
  bool both_components = false;
  double tc_weight = 0.0;             // 0: no T_c term
  std::vector<double> frame_weights;  // W_s, one per stage (empty: 1 each)
  std::vector<double> zone_edges;     // m: empty (one zone, "all") or 2 increasing |x| edges
  std::vector<double> zone_weights;   // v_z, one per zone (empty: 1 each)
  bool zncc_weights = false;          // q_n from the measured field's ZNCC (below); false: q_n = 1
};

// The zones' names for the edges of PivFieldSettings: {"all"} or {"gate", "flanks", "outside"}.
std::vector<std::string> zone_names(const std::vector<double>& zone_edges);

struct PivFieldMisfit {
  double misfit = 0.0;
  std::vector<double> stage_errors;              // e_s
  std::vector<int> stage_nodes;                  // nodes compared per stage
  std::vector<std::vector<double>> zone_errors;  // [stage][zone], unweighted; NaN: no node there
  double tc_term = 0.0;
};

class PivFieldObjective {
 public:
  PivFieldObjective(std::vector<measure::DisplacementGrid> measured, PivFieldSettings s = {}, double tc_measured = 0.0);
  // InputError for weights of the wrong count or sign, or zone edges not 0 < a < b.
  // `simulated[s]` on the same grid as measured[s]; tc_simulated used when tc_weight > 0.
  // InputError for mismatched grids, a stage without common valid nodes or a bad T_c.
  PivFieldMisfit operator()(const std::vector<measure::DisplacementGrid>& simulated, double tc_simulated = 0.0) const;

 private:
  std::vector<measure::DisplacementGrid> measured_;
  PivFieldSettings s_;
  double tc_measured_;
};

}  // namespace demcal::objectives
