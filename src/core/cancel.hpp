// SPDX-License-Identifier: GPL-3.0-or-later
// Stopping a run from outside, at once: a caller (the Python module, on Ctrl-C or when a progress
// callback raises) owns a CancelToken and makes it the current one of the thread that starts the
// work (CancelScope); the evaluators carry it into the threads they start, and every simulation
// checks it after each step (one relaxed atomic load) and throws Cancelled, a SimulationError, so
// that whatever catches a failed run (a seed, a batch point) ends it as failed and moves on; with
// the token set, every later run ends at its first step, and the caller discards the results.
#pragma once
#include <atomic>

#include "core/error.hpp"

namespace demcal {

struct CancelToken {
  std::atomic<bool> requested{false};
};

class Cancelled : public SimulationError {
 public:
  explicit Cancelled(long long step) : SimulationError("cancelled (the caller asked the run to stop)", step) {}
};

namespace detail {
inline CancelToken*& current_cancel_token() {
  thread_local CancelToken* t = nullptr;
  return t;
}
}  // namespace detail

// The calling thread's token (null: none), to hand to threads it starts.
inline CancelToken* current_cancel_token() { return detail::current_cancel_token(); }

// Makes `t` the calling thread's token for the scope (null: none), restoring the previous one.
class CancelScope {
 public:
  explicit CancelScope(CancelToken* t) : previous_(detail::current_cancel_token()) {
    detail::current_cancel_token() = t;
  }
  ~CancelScope() { detail::current_cancel_token() = previous_; }
  CancelScope(const CancelScope&) = delete;
  CancelScope& operator=(const CancelScope&) = delete;

 private:
  CancelToken* previous_;
};

// Throws Cancelled when the calling thread's token asks to stop.
inline void check_cancelled(long long step) {
  const CancelToken* t = detail::current_cancel_token();
  if (t != nullptr && t->requested.load(std::memory_order_relaxed)) throw Cancelled(step);
}

}  // namespace demcal
