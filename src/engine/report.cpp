// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/report.hpp"

#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <vector>

namespace demcal::report {

namespace {

std::mutex& sink_mutex() {
  static std::mutex m;
  return m;
}
Sink& current() {
  static Sink s;
  return s;
}

// Formats, then hands the text to write(), which reads the sink under the lock (reading it here,
// outside the lock, would race with a ScopedSink on another thread).
void vformat(Channel channel, const char* fmt, va_list args) {
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  if (n <= 0) return;
  std::vector<char> text(static_cast<std::size_t>(n) + 1);
  std::vsnprintf(text.data(), text.size(), fmt, args);
  write(channel, std::string_view(text.data(), static_cast<std::size_t>(n)));
}

}  // namespace

ScopedSink::ScopedSink(Sink sink) {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  previous_ = std::move(current());
  current() = std::move(sink);
}

ScopedSink::~ScopedSink() {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  current() = std::move(previous_);
}

Sink installed() {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  return current();
}

Sink terminal() {
  return [](Channel channel, std::string_view text) {
    std::FILE* f = channel == Channel::Error ? stderr : stdout;
    std::fwrite(text.data(), 1, text.size(), f);
    std::fflush(f);
  };
}

void write(Channel channel, std::string_view text) {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  if (current()) current()(channel, text);
}

void printf(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  vformat(Channel::Progress, fmt, args);
  va_end(args);
}

void eprintf(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  vformat(Channel::Error, fmt, args);
  va_end(args);
}

}  // namespace demcal::report
