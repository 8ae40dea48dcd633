// SPDX-License-Identifier: GPL-3.0-or-later
#include "calib/batch.hpp"

#include "core/bytes.hpp"
#include "core/cancel.hpp"

#include <omp.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <future>
#include <stdexcept>
#include <thread>

#ifdef DEMCAL_HAVE_MPI
#include <mpi.h>
#endif

#include "core/error.hpp"

namespace demcal::calib {

namespace {

ProcessGroup g_group;

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

// --- message framing: little-endian native layout (the evaluations: core/evaluation.hpp) ---
using bytes::put;
template <class T>
T get(const std::string& s, std::size_t& at) {
  return bytes::get<T>(s, at, "truncated evaluation message");
}

Evaluation evaluate_guarded(const PointEvaluator& f, const BatchPoint& p) {
  const auto t0 = std::chrono::steady_clock::now();
  Evaluation e;
  try {
    e = f(p);
  } catch (const std::exception& err) {
    e = Evaluation{};
    e.failed = true;
    e.message = err.what();
  }
  e.x = p.x;
  e.index = static_cast<std::int64_t>(p.index);
  if (e.wall_seconds == 0.0)
    e.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

// The evaluations running in this process.
struct LocalSlots {
  struct Running {
    std::size_t index;
    std::future<Evaluation> result;
  };
  std::vector<Running> running;
  int capacity = 1;

  bool has_room() const { return static_cast<int>(running.size()) < capacity; }
  void start(const std::vector<BatchPoint>& points, std::size_t index, const PointEvaluator& f) {
    const BatchPoint* p = &points.at(index);
    CancelToken* cancel = current_cancel_token();  // the caller's stop request reaches every point's thread
    running.push_back({index, std::async(std::launch::async, [p, &f, cancel] {
                         const CancelScope scope(cancel);
                         return evaluate_guarded(f, *p);
                       })});
  }
  // Collects the finished ones (waits up to `wait` for the first).
  template <class Fn>
  bool collect(std::chrono::milliseconds wait, Fn&& done) {
    bool any = false;
    for (std::size_t k = 0; k < running.size();) {
      if (running[k].result.wait_for(any ? std::chrono::milliseconds(0) : wait) == std::future_status::ready) {
        BatchResult r{running[k].index, running[k].result.get(), g_group.rank};
        running.erase(running.begin() + static_cast<long>(k));
        done(r);
        any = true;
      } else {
        ++k;
      }
    }
    return any;
  }
};

#ifdef DEMCAL_HAVE_MPI
enum Tag : int { kHello = 11, kResult = 12, kAssign = 13, kStop = 14 };

void send_bytes(const std::string& s, int to, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

std::string recv_bytes(const MPI_Status& st) {
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

// A worker rank: asks for as many points as it has slots, returns each result (which asks for the
// next one), until rank 0 says stop.
void worker_loop(const std::vector<BatchPoint>& points, const PointEvaluator& f, LocalSlots& slots) {
  std::string hello;
  put<std::int32_t>(hello, slots.capacity);
  send_bytes(hello, 0, kHello);
  bool stop = false;
  while (!stop) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      const std::string msg = recv_bytes(st);
      if (st.MPI_TAG == kStop) {
        stop = true;
      } else if (st.MPI_TAG == kAssign) {
        std::size_t at = 0;
        slots.start(points, static_cast<std::size_t>(get<std::uint64_t>(msg, at)), f);
      }
      continue;
    }
    const bool any = slots.collect(std::chrono::milliseconds(5), [&](const BatchResult& r) {
      std::string m;
      put<std::uint64_t>(m, r.index);
      m += pack_evaluation(r.evaluation);
      send_bytes(m, 0, kResult);
    });
    if (!any && slots.running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}
#endif

}  // namespace

ProcessGroupScope::ProcessGroupScope(int& argc, char**& argv) {
#ifdef DEMCAL_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_group.mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_group.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_group.size);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, g_group.rank, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &g_group.ranks_on_node);
  MPI_Comm_free(&node);
#else
  (void)argc, (void)argv;
  if (launched_by_mpi() && std::getenv("OMPI_COMM_WORLD_RANK") &&
      std::string(std::getenv("OMPI_COMM_WORLD_RANK")) != "0")
    throw InputError("this demcal was built without MPI (OpenMPI not found at build time): run it without mpirun");
#endif
}

ProcessGroupScope::~ProcessGroupScope() {
#ifdef DEMCAL_HAVE_MPI
  if (g_group.mpi) MPI_Finalize();
#endif
}

void ProcessGroupScope::abort(int code) {
#ifdef DEMCAL_HAVE_MPI
  if (g_group.mpi && g_group.size > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  (void)code;
}

const ProcessGroup& process_group() { return g_group; }

bool built_with_mpi() {
#ifdef DEMCAL_HAVE_MPI
  return true;
#else
  return false;
#endif
}

int cores_of_this_process() {
  const int mask = omp_get_num_procs();
  const int machine = static_cast<int>(std::thread::hardware_concurrency());
  if (machine > 0 && mask < machine) return std::max(1, mask);
  return std::max(1, (machine > 0 ? machine : mask) / std::max(1, g_group.ranks_on_node));
}

std::vector<std::string> all_gather(const std::string& mine) {
#ifdef DEMCAL_HAVE_MPI
  if (g_group.mpi && g_group.size > 1) {
    int n = static_cast<int>(mine.size());
    std::vector<int> sizes(static_cast<std::size_t>(g_group.size)), offsets(sizes.size());
    MPI_Allgather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, MPI_COMM_WORLD);
    int total = 0;
    for (std::size_t r = 0; r < sizes.size(); ++r) offsets[r] = total, total += sizes[r];
    std::string all(static_cast<std::size_t>(total), '\0');
    MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), sizes.data(), offsets.data(), MPI_BYTE, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (std::size_t r = 0; r < sizes.size(); ++r) out.push_back(all.substr(offsets[r], sizes[r]));
    return out;
  }
#endif
  return {mine};
}

void barrier() {
#ifdef DEMCAL_HAVE_MPI
  if (g_group.mpi && g_group.size > 1) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

int batch_slots(const BatchSettings& s) {
  if (s.slots > 0) return s.slots;
  return std::max(1, cores_of_this_process() / std::max(1, s.threads_per_evaluation));
}

void run_batch(const std::vector<BatchPoint>& points, const std::vector<std::size_t>& todo,
               const PointEvaluator& evaluate, const BatchSettings& settings,
               const std::function<void(const BatchResult&)>& on_result) {
  for (std::size_t k = 0; k < points.size(); ++k)
    if (points[k].index != k)
      throw InputError("run_batch: point " + std::to_string(k) + " carries index " + std::to_string(points[k].index));
  LocalSlots slots;
  slots.capacity = batch_slots(settings);
#ifdef DEMCAL_HAVE_MPI
  if (g_group.mpi && g_group.size > 1 && !g_group.is_root()) {
    worker_loop(points, evaluate, slots);
    return;
  }
#endif
  std::deque<std::size_t> pending(todo.begin(), todo.end());
  for (std::size_t i : pending)
    if (i >= points.size()) throw InputError("run_batch: index " + std::to_string(i) + " is not a point");
  std::size_t received = 0;
  const std::size_t total = pending.size();
  const auto done = [&](const BatchResult& r) {
    ++received;
    on_result(r);
  };
#ifdef DEMCAL_HAVE_MPI
  const bool distributed = g_group.mpi && g_group.size > 1;
  std::vector<int> wanted(static_cast<std::size_t>(g_group.size), 0);
#endif
  while (received < total) {
    while (slots.has_room() && !pending.empty()) {
      slots.start(points, pending.front(), evaluate);
      pending.pop_front();
    }
    bool busy = false;
#ifdef DEMCAL_HAVE_MPI
    if (distributed) {
      int flag = 1;
      while (flag) {
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
        if (!flag) break;
        busy = true;
        const std::string msg = recv_bytes(st);
        std::size_t at = 0;
        if (st.MPI_TAG == kHello) {
          wanted[st.MPI_SOURCE] += get<std::int32_t>(msg, at);
        } else if (st.MPI_TAG == kResult) {
          const auto index = static_cast<std::size_t>(get<std::uint64_t>(msg, at));
          done({index, unpack_evaluation(msg.substr(at)), st.MPI_SOURCE});
          wanted[st.MPI_SOURCE] += 1;
        }
      }
      for (int r = 1; r < g_group.size; ++r)
        while (wanted[r] > 0 && !pending.empty()) {
          std::string m;
          put<std::uint64_t>(m, pending.front());
          pending.pop_front();
          send_bytes(m, r, kAssign);
          --wanted[r];
        }
    }
#endif
    busy |= slots.collect(std::chrono::milliseconds(busy ? 0 : 5), done);
    if (!busy && slots.running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
#ifdef DEMCAL_HAVE_MPI
  if (distributed)
    for (int r = 1; r < g_group.size; ++r) send_bytes(std::string(), r, kStop);
#endif
}

}  // namespace demcal::calib
