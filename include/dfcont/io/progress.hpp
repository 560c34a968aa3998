#pragma once
// Progress of a long loop on stderr: "LABEL: 12/60 (WHAT), 3.1 s, about 12 s left". Lines come at
// most every `every` seconds (and for the last step), so short runs stay quiet; --quiet silences.
#include <chrono>
#include <functional>
#include <memory>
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

// Where progress goes besides stderr (the Python module's callback): every step of every
// Progress on this thread, quiet ones too (e.quiet), unthrottled. A sink belongs to the thread
// that installs it, so two callers on two threads never see each other's events; a thread that
// works for another (a study's pool) installs the caller's sink with ProgressSink(current()).
struct ProgressEvent {
  std::string label, what;
  int done = 0, total = 0;
  double elapsed = 0.0, left = 0.0;  // seconds; left < 0 when unknown
  bool quiet = false;                // the Progress was made quiet: not for display
};
struct ProgressSinkFn {
  std::function<void(const ProgressEvent&)> fn;
  bool replaces_stderr = true;  // false: stderr lines still come (the sink only watches)
};
class ProgressSink {
 public:
  explicit ProgressSink(std::shared_ptr<const ProgressSinkFn> sink);
  ~ProgressSink();
  ProgressSink(const ProgressSink&) = delete;
  ProgressSink& operator=(const ProgressSink&) = delete;
  // This thread's sink, to pass to threads that work for it (null when none).
  static std::shared_ptr<const ProgressSinkFn> current();

 private:
  std::shared_ptr<const ProgressSinkFn> previous_;
};

// "3.1 s", "2 min 05 s", "1 h 02 min" for a duration in seconds.
std::string duration_text(double seconds);

}  // namespace dfcont::io
