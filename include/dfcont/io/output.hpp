#pragma once
// Result files: CSV and JSON built in memory and written atomically (write to a
// temporary name, then rename), so a file that exists is always complete.
#include <map>
#include <nlohmann/json.hpp>
#include <memory>
#include <string>
#include <vector>

namespace dfcont::io {

void write_atomic(const std::string& path, const std::string& content);
// A set of files (path, content) written together: every temporary file is complete before the
// first is renamed into place; a failed write removes all temporaries and replaces nothing.
// Each SVG of the set gets its PNG beside it (rsvg-convert, librsvg2-bin) when that is installed
// (DFCONT_PNG=0: none); a PNG that cannot be made is left out with a note on stderr.
void write_set(const std::vector<std::pair<std::string, std::string>>& files);
// Checks that `dir` can be made and a file written there (before a long computation); a
// directory it had to make is removed again, so bad input leaves nothing (the run makes it when
// it claims it).
void check_writable(const std::string& dir);
// Claims `dir` for one run while the handle lives: an advisory lock (flock on DIR/.dfcont-lock,
// released by the OS if the process dies) refuses a second run at once, naming it; a directory
// stamped by a different command line is never silently replaced (error naming both), while the
// same command line may rerun into its own directory. The stamp (DIR/.dfcont-run) is written with
// each result set written into DIR, never before. A directory the claim made that got nothing is
// removed when the handle goes (bad input found late leaves nothing behind).
class OutputClaim {
 public:
  OutputClaim(const std::string& dir, const std::string& command_line);
  ~OutputClaim();
  OutputClaim(OutputClaim&&) noexcept;
  OutputClaim(const OutputClaim&) = delete;
  OutputClaim& operator=(const OutputClaim&) = delete;
  OutputClaim& operator=(OutputClaim&&) = delete;

 private:
  struct State;
  std::unique_ptr<State> s_;
};
[[nodiscard]] OutputClaim claim_output_dir(const std::string& dir, const std::string& command_line);

// SIGINT and SIGTERM end the process as before (killed by the signal, 130/143 to a shell), but
// first: temporaries of a result set being written are removed (the old set stays), and empty
// directories a claim made are removed. For the CLI; the Python module leaves signals to Python.
void install_signal_cleanup();
// Creates the directory (and parents); error names it.
void ensure_dir(const std::string& dir);

class Csv {
 public:
  explicit Csv(std::vector<std::string> header, std::vector<std::string> comments = {});
  Csv& row(const std::vector<double>& values);
  // A row whose leading cells are text.
  Csv& row(const std::vector<std::string>& text, const std::vector<double>& values);
  std::string str() const;

 private:
  std::string body_;
  std::size_t width_;
};

// A JSON value for summaries, kept in nlohmann/json (insertion order preserved), built by
// chained set/push. NaN and infinities are written as null; invalid UTF-8 is replaced, not thrown.
class Json {
 public:
  using Native = nlohmann::ordered_json;
  Json() = default;
  Json(std::nullptr_t) {}
  Json(double d) : v_(d) {}
  Json(int i) : v_(i) {}
  Json(std::size_t i) : v_(i) {}
  Json(bool b) : v_(b) {}
  Json(const char* s) : v_(std::string(s)) {}
  Json(std::string s) : v_(std::move(s)) {}
  static Json object() { Json j; j.v_ = Native::object(); return j; }
  static Json array() { Json j; j.v_ = Native::array(); return j; }
  static Json from_native(Native n) { Json j; j.v_ = std::move(n); return j; }
  Json& set(const std::string& key, Json value);  // object
  Json& push(Json value);                          // array
  bool is_object() const { return v_.is_object(); }
  const Native& native() const { return v_; }
  std::string dump(int indent = 2) const;

 private:
  Native v_;
};

}  // namespace dfcont::io
