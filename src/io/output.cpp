#include "dfcont/io/output.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dfcont/error.hpp"

extern char** environ;

namespace dfcont::io {

namespace fs = std::filesystem;

namespace {
std::string tmp_name(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

// Writes the temporary file of `path`; on failure removes it and throws.
void write_tmp(const std::string& path, const std::string& content) {
  const std::string tmp = tmp_name(path);
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  out << content;
  out.flush();
  if (!out) {
    out.close();
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(path + ": write failed (disk full?)");
  }
}

// Every file of the set is complete before the first is replaced.
void rename_all(const std::vector<std::pair<std::string, std::string>>& files) {
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code ec;
    fs::rename(tmp_name(files[i].first), files[i].first, ec);
    if (ec) {
      for (std::size_t j = i; j < files.size(); ++j) fs::remove(tmp_name(files[j].first), ec);
      throw Error(files[i].first + ": cannot rename temporary file: " + ec.message() +
                  (i > 0 ? " (the set is incomplete: " + std::to_string(i) + " of " + std::to_string(files.size()) +
                               " files replaced)"
                         : ""));
    }
  }
}

// DFCONT_PNG=0: no PNGs.
bool png_off() {
  const char* env = std::getenv("DFCONT_PNG");
  return env && std::string(env) == "0";
}

// rsvg-convert (librsvg2-bin) renders svg to png; false when it is missing or fails.
bool rsvg_convert(const std::string& svg, const std::string& png) {
  std::string a0 = "rsvg-convert", a1 = "-o", a2 = png, a3 = svg;
  char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), nullptr};
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);  // its warnings are not ours
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "rsvg-convert", &fa, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return false;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// The PNG of every SVG in the set, rendered from its temporary file; a PNG that cannot be made is
// left out (and any old one removed, so a PNG never shows an older result than its SVG).
std::vector<std::pair<std::string, std::string>> with_pngs(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::pair<std::string, std::string>> pngs;
  static bool warned = false;
  const bool off = png_off();
  for (const auto& [path, content] : files) {
    if (path.size() < 4 || path.compare(path.size() - 4, 4, ".svg") != 0) continue;
    const std::string png = path.substr(0, path.size() - 4) + ".png";
    if (!off && rsvg_convert(tmp_name(path), tmp_name(png))) {
      pngs.push_back({png, ""});
      continue;
    }
    std::error_code ec;
    fs::remove(tmp_name(png), ec);
    fs::remove(png, ec);
    if (!off && !warned) {
      std::cerr << "note: no PNG for " << path << " (rsvg-convert from librsvg2-bin not found or failed); SVG only\n";
      warned = true;
    }
  }
  return pngs;
}
}  // namespace

void write_atomic(const std::string& path, const std::string& content) { write_set({{path, content}}); }

void write_set(const std::vector<std::pair<std::string, std::string>>& files) {
  std::size_t written = 0;
  try {
    for (; written < files.size(); ++written) write_tmp(files[written].first, files[written].second);
  } catch (...) {
    std::error_code ec;
    for (std::size_t i = 0; i < written; ++i) fs::remove(tmp_name(files[i].first), ec);
    throw;
  }
  const auto pngs = with_pngs(files);
  std::vector<std::pair<std::string, std::string>> all = files;
  all.insert(all.end(), pngs.begin(), pngs.end());
  rename_all(all);
}


void check_writable(const std::string& dir) {
  // The outermost directory this probe creates goes again: bad input must leave nothing behind.
  std::error_code ec;
  fs::path made;
  for (fs::path p = fs::absolute(dir, ec); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    made = p;
    if (p == p.parent_path()) break;
  }
  ensure_dir(dir);
  struct Undo {
    const fs::path& top;
    ~Undo() {
      std::error_code e;
      if (!top.empty()) fs::remove_all(top, e);
    }
  } undo{made};
  const std::string probe = tmp_name(dir + "/.dfcont_probe");
  {
    std::ofstream out(probe, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(dir + ": output directory is not writable");
  }
  fs::remove(probe, ec);
}

void claim_output_dir(const std::string& dir, const std::string& command_line) {
  ensure_dir(dir);
  const std::string stamp = dir + "/.dfcont-run";
  std::ifstream in(stamp);
  std::string previous;
  // A directory holding only a stamp (a run that failed before writing) may be taken over.
  auto has_results = [&] {
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') return true;
    return false;
  };
  if (in && std::getline(in, previous) && previous != command_line && has_results())
    throw Error(dir + ": holds the results of '" + previous + "'; give this run another --out DIR (or delete the directory)");
  write_atomic(stamp, command_line + "\n");
}

void ensure_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw Error(dir + ": cannot create output directory" + (ec ? ": " + ec.message() : ""));
}

namespace {
std::string number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt(v);
}
}  // namespace

Csv::Csv(std::vector<std::string> header, std::vector<std::string> comments) : width_(header.size()) {
  for (const auto& c : comments)
    if (!c.empty()) body_ += "# " + c + "\n";
  for (std::size_t i = 0; i < header.size(); ++i) body_ += (i ? "," : "") + header[i];
  body_ += "\n";
}

Csv& Csv::row(const std::vector<double>& values) { return row({}, values); }

Csv& Csv::row(const std::vector<std::string>& text, const std::vector<double>& values) {
  if (text.size() + values.size() != width_) throw Error("internal: CSV row width does not match its header");
  std::string line;  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "," + string temporaries
  for (const auto& t : text) {
    if (!line.empty()) line += ',';
    line += t;
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!(text.empty() && i == 0)) line += ',';
    line += number(values[i]);
  }
  body_ += line;
  body_ += '\n';
  return *this;
}

std::string Csv::str() const { return body_; }

Json& Json::set(const std::string& key, Json value) {
  v_[key] = std::move(value.v_);
  return *this;
}

Json& Json::push(Json value) {
  v_.push_back(std::move(value.v_));
  return *this;
}

std::string Json::dump(int indent) const {
  return v_.dump(indent, ' ', false, Native::error_handler_t::replace) + "\n";
}

}  // namespace dfcont::io
