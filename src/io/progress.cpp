#include "dfcont/io/progress.hpp"

#include <cmath>
#include <cstdio>
#include <utility>
#include <iostream>

namespace dfcont::io {

namespace {
thread_local std::shared_ptr<const ProgressSinkFn> this_thread_sink;
}  // namespace

ProgressSink::ProgressSink(std::shared_ptr<const ProgressSinkFn> sink)
    : previous_(std::exchange(this_thread_sink, std::move(sink))) {}

ProgressSink::~ProgressSink() { this_thread_sink = std::move(previous_); }

std::shared_ptr<const ProgressSinkFn> ProgressSink::current() { return this_thread_sink; }

Progress::Progress(std::string label, int total, bool quiet, double every)
    : label_(std::move(label)), total_(total), quiet_(quiet), every_(every), t0_(std::chrono::steady_clock::now()) {}

std::string duration_text(double s) {
  char b[48];
  if (s < 60) std::snprintf(b, sizeof b, "%.1f s", s);
  else if (s < 3600) std::snprintf(b, sizeof b, "%d min %02d s", int(s / 60), int(std::fmod(s, 60.0)));
  else std::snprintf(b, sizeof b, "%d h %02d min", int(s / 3600), int(std::fmod(s, 3600.0) / 60));
  return b;
}

void Progress::step(int done, const std::string& what) {
  const ProgressSinkFn* sink = this_thread_sink.get();
  if (quiet_ && !sink) return;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  if (sink) {
    sink->fn({label_, what, done, total_, t, done < total_ && done > 0 ? t / done * (total_ - done) : -1.0, quiet_});
    if (sink->replaces_stderr) return;
  }
  if (quiet_) return;
  if (done < total_ && t - last_ < every_) return;
  last_ = t;
  std::string line = label_ + ": " + std::to_string(done) + "/" + std::to_string(total_);
  if (!what.empty()) line += " (" + what + ")";
  line += ", " + duration_text(t);
  if (done < total_ && done > 0) line += ", about " + duration_text(t / done * (total_ - done)) + " left";
  std::cerr << line << "\n";
}

}  // namespace dfcont::io
