#pragma once
// Result files: CSV and JSON built in memory and written atomically (write to a
// temporary name, then rename), so a file that exists is always complete.
#include <map>
#include <memory>
#include <string>
#include <variant>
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
// Claims `dir` for one run: a stamp file records the command line that writes there; a directory
// stamped by a different command line is never silently replaced (error naming both). The same
// command line may rerun into its own directory.
void claim_output_dir(const std::string& dir, const std::string& command_line);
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

// Minimal JSON value for summaries.
class Json {
 public:
  using Object = std::vector<std::pair<std::string, Json>>;
  using Array = std::vector<Json>;
  Json() : v_(nullptr) {}
  Json(std::nullptr_t) : v_(nullptr) {}
  Json(double d) : v_(d) {}
  Json(int i) : v_(static_cast<double>(i)) {}
  Json(std::size_t i) : v_(static_cast<double>(i)) {}
  Json(bool b) : v_(b) {}
  Json(const char* s) : v_(std::string(s)) {}
  Json(std::string s) : v_(std::move(s)) {}
  static Json object() { Json j; j.v_ = Object{}; return j; }
  static Json array() { Json j; j.v_ = Array{}; return j; }
  Json& set(const std::string& key, Json value);  // object
  Json& push(Json value);                          // array
  bool is_object() const { return std::holds_alternative<Object>(v_); }
  const Object& items() const { return std::get<Object>(v_); }  // object
  std::string dump(int indent = 2) const;

 private:
  void dump_to(std::string& out, int indent, int depth) const;
  std::variant<std::nullptr_t, double, bool, std::string, Object, Array> v_;
};

}  // namespace dfcont::io
