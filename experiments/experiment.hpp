// SPDX-License-Identifier: GPL-3.0-or-later
// The experiment protocol: what every virtual lab test (lifting cylinder, sinkhole trapdoor, and
// the next one: a rotating drum, a shear box) offers to the one multi-seed evaluator
// (engine/evaluator.hpp) and the one calibration engine (objectives/engine.hpp).
//
//   inputs()        named, typed inputs with unit and physical range (core/fields.hpp); set()
//                   refuses a value outside its range
//   packing_key()   every input the packing depends on, one "key = value" per line: a packing is
//                   re-used only where this text is identical
//   prepare()       fill, settle, compact: the packing (the expensive part, shared by candidates
//                   whose inputs leave the key unchanged)
//   run()           the test from a packing (lift + rest; open + drain) -> measurements in memory
//                   (measure/measurements.hpp), by the names measurement_names() lists
//
// An experiment object holds one full set of inputs (seed and thread count included); it is
// cloned per seed and per candidate, so prepare() and run() are const and thread-safe.
//
// How to add one: experiments/<name>/<name>.{hpp,cpp} with its Spec, field table and protocol
// (see lifting_cylinder), one row in experiments/experiment.cpp, and a test on a tiny scene.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/fields.hpp"
#include "measure/measurements.hpp"
#include "sim/world.hpp"

namespace demcal::experiments {

using StageProgress = std::function<void(const std::string& stage, const World&)>;

using measure::FrameRequest;

class Experiment {
 public:
  virtual ~Experiment() = default;
  virtual std::string name() const = 0;
  virtual std::unique_ptr<Experiment> clone() const = 0;

  virtual FieldSchema inputs() const = 0;
  virtual void set(const std::string& input, double value) = 0;  // InputError: unknown, out of range
  virtual double get(const std::string& input) const = 0;
  virtual void set_seed(std::uint64_t seed) = 0;
  virtual void set_threads(int threads) = 0;
  virtual std::uint64_t seed() const = 0;

  // Inputs that are not numbers (e.g. contact_model = "hertz_mindlin_cdt", periodic_y = true):
  // their names, and set_option(name, text) with booleans as "true" / "false".
  virtual std::vector<std::string> option_names() const { return {}; }
  virtual void set_option(const std::string& name, const std::string& value);
  // Called once the experiment's table is read: the inputs as they are now are those its packing
  // is made with (an experiment whose candidates' friction acts from the test's start, as the
  // sinkhole's does, keeps its packing when they change); nothing for the others.
  virtual void fix_packing_inputs() {}

  virtual std::vector<std::string> measurement_names() const = 0;
  // Frames to gather during run(); an experiment without displacement fields refuses a request.
  virtual void request_frames(const FrameRequest& request);

  virtual std::string packing_key() const = 0;
  virtual World prepare(const StageProgress& progress = {}) const = 0;
  virtual measure::Measurements run(World packing, const StageProgress& progress = {}) const = 0;
};

// The registry: the experiments a study may name, with their default inputs.
struct ExperimentInfo {
  std::string name, description;
  std::function<std::unique_ptr<Experiment>()> make;
};
const std::vector<ExperimentInfo>& experiment_registry();
std::unique_ptr<Experiment> make_experiment(const std::string& name);  // InputError listing the known

}  // namespace demcal::experiments
