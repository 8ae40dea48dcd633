// SPDX-License-Identifier: GPL-3.0-or-later
// Typed errors. Input problems are found once at the edge (config parsing, scene set-up) and
// name what was wrong; physics problems during a run say at which step, for which particles, and
// what the likely cause is. Callers (calibration) catch SimulationError to penalise a candidate.
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>

namespace demcal {

// Bad user input: a file, key or value that cannot be used. The message names all of them.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file the system would not let demcal write or read back (a full disk, a file-size limit, an
// I/O error, no permission). The message names the file and the system's reason; the previous
// good version of the file is left as it was.
class OutputError : public std::runtime_error {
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

// Runs `write`, which writes a file that accompanies a result (a pile to look at, a packing to
// re-use) but is not the result. A write that fails is returned as a note ("" when it worked)
// instead of thrown, so the result it accompanies is kept and logged and the note reported.
template <class Write>
std::string side_file(const std::string& what, Write&& write) {
  try {
    write();
    return "";
  } catch (const OutputError& e) {
    return what + " not written: " + e.what();
  } catch (const std::filesystem::filesystem_error& e) {
    return what + " not written: " + e.what();
  }
}

}  // namespace demcal
