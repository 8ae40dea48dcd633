// SPDX-License-Identifier: GPL-3.0-or-later
// Where the study runner's lines go. The runner computes and writes its files; it never prints.
// Its progress, banners and summaries are handed to the sink the caller installed for the
// duration of a call: the command line (src/app) installs one that prints to the terminal,
// Python forwards them or drops them. With no sink installed the lines go nowhere.
//
// One sink for the process (evaluation threads report too), guarded by a mutex; a sink sees whole
// lines or parts of one in the order they were written.
#pragma once
#include <functional>
#include <string>
#include <string_view>

namespace demcal::report {

enum class Channel { Progress, Error };
using Sink = std::function<void(Channel, std::string_view)>;

// Installs `sink` for as long as this object lives (the previous one afterwards).
class ScopedSink {
 public:
  explicit ScopedSink(Sink sink);
  ~ScopedSink();
  ScopedSink(const ScopedSink&) = delete;
  ScopedSink& operator=(const ScopedSink&) = delete;

 private:
  Sink previous_;
};

// The sink of the terminal: progress to stdout, errors to stderr, each flushed at once.
Sink terminal();

// A copy of the sink installed now (empty if none): to pass some lines on from a narrower sink.
Sink installed();

// Hand a formatted text to the sink (printf's rules).
void printf(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void eprintf(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void write(Channel channel, std::string_view text);

}  // namespace demcal::report
