// SPDX-License-Identifier: GPL-3.0-or-later
// Google Benchmark of the evaluation log's append (issue 13, item 2): the cost of the N-th append
// to a log that holds N - 1 evaluations, for N = 50, 500 and 5,000, and of 5,000 appends in a row
// followed by the merge into the HDF5 file at close. Before the journal, every append rewrote the
// whole file (27 ms at 250 entries, 0.4-0.6 s at 1,500).
//   ./build/release/demcal_microbench --benchmark_filter=EvaluationLog
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "io/evaluation_log.hpp"

namespace {

demcal::Evaluation sample(int k) {
  demcal::Evaluation e;
  e.x = {0.001 * k, 0.4};
  e.seeds = {1, 2, 3, 4};
  e.values = {28.1, 29.3, 27.7, 28.8};
  e.objective = 0.5;
  e.wall_seconds = 150;
  e.index = k;
  return e;
}

std::string scratch(const char* name) {
  const auto p = std::filesystem::temp_directory_path() / (std::string(name) + std::to_string(::getpid()) + ".h5");
  std::filesystem::remove(p);
  std::filesystem::remove(p.string() + ".journal");
  return p.string();
}

void EvaluationLog_NthAppend(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string path = scratch("demcal_bench_log_");
  demcal::io::Hdf5EvaluationLog log(path, {"rolling_friction", "friction"}, "config", false);
  for (int k = 0; k + 1 < n; ++k) log.append(sample(k));
  for (auto _ : state) log.append(sample(n));  // the n-th, (n+1)-th, ...: each as costly as the n-th
  state.counters["entries_before"] = n - 1;
}
BENCHMARK(EvaluationLog_NthAppend)->Arg(50)->Arg(500)->Arg(5000)->Iterations(200)->Unit(benchmark::kMicrosecond);

void EvaluationLog_5000AppendsAndClose(benchmark::State& state) {
  for (auto _ : state) {
    const std::string path = scratch("demcal_bench_log5k_");
    demcal::io::Hdf5EvaluationLog log(path, {"rolling_friction", "friction"}, "config", false);
    for (int k = 0; k < 5000; ++k) log.append(sample(k));
    log.close();  // the one merge into the HDF5 file
  }
}
BENCHMARK(EvaluationLog_5000AppendsAndClose)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace
