// SPDX-License-Identifier: GPL-3.0-or-later
// Batches of independent evaluations: sweep points, sensitivity samples, multi-seed runs. Each
// point is one simulation (or K seeds of one); none depends on another, so they run side by side,
// on the cores of this process and, when demcal is started by mpirun (and built with OpenMPI),
// across MPI ranks.
//
// Cores (the policy, also in README.md):
//   - An evaluation runs with `threads_per_evaluation` OpenMP threads (default 1: on the small
//     scenes of a study, independent runs scale better than threads, and the bits of a run depend
//     on its thread count only, not on where or beside what it runs).
//   - A process runs `slots` evaluations at once. slots = 0 means: the cores of this process /
//     threads_per_evaluation (at least 1). The cores of a process are its CPU affinity mask when
//     the launcher bound it to fewer cores than the machine has (mpirun --bind-to core), otherwise
//     the machine's cores divided among the ranks on that machine.
//   - Sequential searches (NLopt in `demcal calibrate`) instead run a candidate's seeds side by side.
//
// MPI: rank 0 holds the list of points still to do, hands them out one at a time to whichever
// slot (its own or another rank's) is free, and receives every result; only rank 0 calls
// on_result, so only rank 0 writes the log. An evaluation that throws is returned as failed with
// its message; the other points go on. If a rank dies outright, mpirun ends the job, but every
// result received so far is already in rank 0's log, and --resume runs only the points missing.
// Every rank must be given the same point list (they all read the same config).
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "calib/optimiser.hpp"

namespace demcal::calib {

// This process in the job: rank 0 of 1 unless started by mpirun with an MPI build.
struct ProcessGroup {
  int rank = 0, size = 1;
  int ranks_on_node = 1;
  bool mpi = false;
  bool is_root() const { return rank == 0; }
};

// Initialises MPI when the process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMI_SIZE
// or PMIX_RANK in the environment) and demcal was built with MPI; otherwise a group of one. The
// scope finalises MPI. abort() ends every rank (after an error on one of them).
class ProcessGroupScope {
 public:
  ProcessGroupScope(int& argc, char**& argv);
  ~ProcessGroupScope();
  ProcessGroupScope(const ProcessGroupScope&) = delete;
  ProcessGroupScope& operator=(const ProcessGroupScope&) = delete;
  static void abort(int code);
};
const ProcessGroup& process_group();
bool built_with_mpi();

// The cores this process may use (see the policy above).
int cores_of_this_process();

struct BatchPoint {
  std::size_t index = 0;  // position in the full point list
  std::vector<double> x;
};

// Evaluates one point. Called on worker threads, several at once: it must be thread-safe.
using PointEvaluator = std::function<Evaluation(const BatchPoint&)>;

struct BatchSettings {
  int slots = 0;                   // evaluations at once in this process; 0 = cores / threads
  int threads_per_evaluation = 1;  // OpenMP threads of one evaluation (for the default slots)
};

struct BatchResult {
  std::size_t index = 0;
  Evaluation evaluation;  // evaluation.x = the point; failed + message when it threw
  int rank = 0;           // where it ran
};

// The number of slots this process runs.
int batch_slots(const BatchSettings& s);

// Runs every point of `points` (on every rank: all pass the same list). `todo` lists the indices to
// run (rank 0's list counts; the others may pass anything). on_result is called on rank 0's
// calling thread, in completion order, the moment each result arrives. Returns when all are done.
void run_batch(const std::vector<BatchPoint>& points, const std::vector<std::size_t>& todo,
               const PointEvaluator& evaluate, const BatchSettings& settings,
               const std::function<void(const BatchResult&)>& on_result);

// Collectives for work that every rank runs in lockstep (a calibration whose candidates' seeds are
// spread over the ranks, engine/evaluator.hpp). all_gather: every rank's bytes, in rank order,
// on every rank ({mine} in a group of one). barrier: returns when every rank has called it.
std::vector<std::string> all_gather(const std::string& mine);
void barrier();

// Serialised form of an Evaluation (core/evaluation.hpp: MPI messages, the log's journal).
using demcal::pack_evaluation;
using demcal::unpack_evaluation;

}  // namespace demcal::calib
