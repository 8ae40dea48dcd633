// Typed errors. Input problems are found once at the edge (config parsing, scene set-up) and
// name what was wrong; physics problems during a run say at which step, for which particles, and
// what the likely cause is. Callers (calibration) catch SimulationError to penalise a candidate.
#pragma once
#include <stdexcept>
#include <string>

namespace demcal {

// Bad user input: a file, key or value that cannot be used. The message names all of them.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run that cannot continue physically (NaN, excessive overlap). Carries the step.
class SimulationError : public std::runtime_error {
 public:
  SimulationError(const std::string& what, long long step) : std::runtime_error(what), step_(step) {}
  long long step() const { return step_; }

 private:
  long long step_;
};

}  // namespace demcal
