#pragma once
// Progress of a long loop on stderr: "LABEL: 12/60 (WHAT), 3.1 s, about 12 s left". Lines come at
// most every `every` seconds (and for the last step), so short runs stay quiet; --quiet silences.
#include <chrono>
#include <functional>
#include <string>

namespace dfcont::io {

class Progress {
 public:
  Progress(std::string label, int total, bool quiet, double every = 2.0);
  // After step `done` (1-based) of total; `what` says what it was.
  void step(int done, const std::string& what = "");

 private:
  std::string label_;
  int total_;
  bool quiet_;
  double every_, last_ = 0.0;
  std::chrono::steady_clock::time_point t0_;
};

// Where progress goes instead of stderr (the Python module's callback): every step of every
// non-quiet Progress, unthrottled. One sink at a time; ProgressSink restores the previous one.
struct ProgressEvent {
  std::string label, what;
  int done = 0, total = 0;
  double elapsed = 0.0, left = 0.0;  // seconds; left < 0 when unknown
};
class ProgressSink {
 public:
  explicit ProgressSink(std::function<void(const ProgressEvent&)> sink);
  ~ProgressSink();
  ProgressSink(const ProgressSink&) = delete;
  ProgressSink& operator=(const ProgressSink&) = delete;

 private:
  std::function<void(const ProgressEvent&)> previous_;
};

// "3.1 s", "2 min 05 s", "1 h 02 min" for a duration in seconds.
std::string duration_text(double seconds);

}  // namespace dfcont::io
