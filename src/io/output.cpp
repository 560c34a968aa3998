#include "dfcont/io/output.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <sys/file.h>
#include <sys/statvfs.h>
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

// --- Signals. While any result set is being written a SIGINT/SIGTERM is only noted; the writer
// looks at it between chunks, removes its temporaries and then dies of it. Otherwise the handler
// removes the empty directories claims made (async-signal-safe calls only) and dies at once.
std::atomic<int> pending_signal{0};
std::atomic<int> writers{0};
struct Slot {  // a claimed directory the claim made, for the handler
  std::atomic<bool> used{false};
  char lock[1024] = {}, dir[1024] = {};
};
Slot slots[32];

[[noreturn]] void die_of(int sig) {
  for (auto& s : slots)
    if (s.used.load()) {
      ::unlink(s.lock);
      ::rmdir(s.dir);  // only when empty
    }
  ::signal(sig, SIG_DFL);
  sigset_t set;  // in the handler the signal is blocked: unblock it so that it kills
  sigemptyset(&set);
  sigaddset(&set, sig);
  ::sigprocmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(sig);
  ::_exit(128 + sig);
}

void on_signal(int sig) {
  if (writers.load() > 0) pending_signal.store(sig);
  else die_of(sig);
}

struct Interrupted {};
void check_interrupt() {
  if (pending_signal.load() != 0) throw Interrupted{};
}

// Writes the temporary file of `path`, in chunks that look for a signal; on failure removes it
// and throws.
void write_tmp(const std::string& path, const std::string& content) {
  const std::string tmp = tmp_name(path);
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  auto fail = [&](auto&& what) {
    out.close();
    std::error_code ec;
    fs::remove(tmp, ec);
    throw what;
  };
  constexpr std::size_t kChunk = std::size_t{1} << 20;
  // Fault injection for the tests: a SIGTERM to itself after the first chunk of a large file.
  static const bool term_in_write = [] {
    const char* f = std::getenv("DFCONT_FAULT");
    return f && std::string(f) == "sigterm-in-write";
  }();
  for (std::size_t at = 0; at < content.size() && out; at += kChunk) {
    if (pending_signal.load() != 0) fail(Interrupted{});
    out.write(content.data() + at, static_cast<std::streamsize>(std::min(kChunk, content.size() - at)));
    if (term_in_write && at == 0 && content.size() > kChunk) ::kill(::getpid(), SIGTERM);
  }
  out.flush();
  if (!out) fail(Error(path + ": write failed (disk full?)"));
}

// --- Claims of this process: directory -> command line, for the stamps write_set adds.
std::mutex claims_mutex;
std::map<std::string, std::string>& claims() {
  static std::map<std::string, std::string> m;
  return m;
}
std::string dir_key(const fs::path& dir) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  return p.lexically_normal().string();
}
const char* const kStamp = "/.dfcont-run";

// The stamp of each claimed directory a set writes into, written with it.
std::vector<std::pair<std::string, std::string>> stamps_for(const std::vector<std::pair<std::string, std::string>>& files) {
  std::lock_guard<std::mutex> lock(claims_mutex);
  std::set<std::string> seen;
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& f : files) {
    const fs::path parent = fs::path(f.first).parent_path();
    const auto it = claims().find(dir_key(parent.empty() ? fs::path(".") : parent));
    if (it == claims().end() || !seen.insert(it->first).second) continue;
    out.push_back({(parent.empty() ? std::string(".") : parent.string()) + kStamp, it->second + "\n"});
  }
  return out;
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

// Less than 1 MiB left where `path` goes (a PNG needs up to a few hundred kB).
bool nearly_full(const std::string& path) {
  struct statvfs st {};
  const std::string dir = fs::path(path).parent_path().empty() ? "." : fs::path(path).parent_path().string();
  if (::statvfs(dir.c_str(), &st) != 0) return false;
  return static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize) < 1048576.0;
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
    // A full disk is a failed write, not a missing renderer: the set fails whole and the old
    // PNG stays (it was deleted, exit 0, with rsvg-convert blamed).
    if (!off && nearly_full(png)) throw Error(png + ": write failed while rendering it from its SVG (disk full?)");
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

void write_set(const std::vector<std::pair<std::string, std::string>>& given) {
  std::vector<std::pair<std::string, std::string>> files = given;
  for (auto& st : stamps_for(given)) files.push_back(std::move(st));
  std::size_t written = 0;
  std::vector<std::pair<std::string, std::string>> all;
  struct Writing {
    Writing() { ++writers; }
    ~Writing() { --writers; }
  } writing;
  auto remove_tmps = [&] {
    std::error_code ec;
    for (std::size_t i = 0; i < written; ++i) fs::remove(tmp_name(files[i].first), ec);
    for (std::size_t i = files.size(); i < all.size(); ++i) fs::remove(tmp_name(all[i].first), ec);
  };
  try {
    for (; written < files.size(); ++written) write_tmp(files[written].first, files[written].second);
    all = files;
    const auto pngs = with_pngs(files);
    all.insert(all.end(), pngs.begin(), pngs.end());
    check_interrupt();
  } catch (const Interrupted&) {
    remove_tmps();
    die_of(pending_signal.load());
  } catch (...) {
    remove_tmps();
    if (const int sig = pending_signal.load(); sig != 0) die_of(sig);  // noted while this set failed
    throw;
  }
  rename_all(all);  // a few renames: the set is then whole; a signal noted meanwhile ends it after
  if (const int sig = pending_signal.load(); sig != 0) die_of(sig);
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

struct OutputClaim::State {
  std::string dir, key, lock;
  int fd = -1;
  bool created = false;
  Slot* slot = nullptr;
  // Unregisters; a directory this claim made that holds nothing but the lock goes again.
  void release() {
    {
      std::lock_guard<std::mutex> g(claims_mutex);
      claims().erase(key);
    }
    if (slot) slot->used.store(false);
    if (created) {
      std::error_code ec;
      fs::remove(lock, ec);
      fs::remove(dir, ec);  // fails, harmlessly, unless empty
    }
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

namespace {
// The lock file's text: who holds it.
std::string holder(int fd) {
  char buf[512] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s.empty() ? "a run that has not said what it is" : s;
}
}  // namespace

OutputClaim::OutputClaim(const std::string& dir, const std::string& command_line) : s_(std::make_unique<State>()) {
  State& st = *s_;
  std::error_code ec;
  st.created = !fs::exists(dir, ec);
  ensure_dir(dir);
  st.dir = dir, st.key = dir_key(dir), st.lock = dir + "/.dfcont-lock";
  try {
    st.fd = ::open(st.lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (st.fd < 0) throw Error(dir + ": cannot create its lock file: " + std::strerror(errno));
    if (::flock(st.fd, LOCK_EX | LOCK_NB) != 0) {
      const std::string other = holder(st.fd);
      st.created = false;  // the other run's directory
      throw Error(dir + ": in use by another run (" + other + "); wait for it to end or give this run another --out DIR");
    }
    const std::string me = "pid " + std::to_string(::getpid()) + ": " + command_line + "\n";
    if (::ftruncate(st.fd, 0) != 0 || ::pwrite(st.fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size()))
      throw Error(dir + ": cannot write its lock file: " + std::strerror(errno));
    std::ifstream in(dir + kStamp);
    std::string previous;
    // A directory holding only a stamp (a run that failed before writing) may be taken over.
    auto has_results = [&] {
      for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename().string()[0] != '.') return true;
      return false;
    };
    if (in && std::getline(in, previous) && previous != command_line && has_results())
      throw Error(dir + ": holds the results of '" + previous + "'; give this run another --out DIR (or delete the directory)");
    {
      std::lock_guard<std::mutex> g(claims_mutex);
      if (!claims().emplace(st.key, command_line).second)
        throw Error(dir + ": already claimed by this process (two outputs into one directory)");
    }
    if (st.created && st.lock.size() < sizeof(Slot::lock) && dir.size() < sizeof(Slot::dir))
      for (auto& sl : slots) {
        bool expected = false;
        if (sl.used.load() || !sl.used.compare_exchange_strong(expected, true)) continue;
        std::memcpy(sl.lock, st.lock.c_str(), st.lock.size() + 1);
        std::memcpy(sl.dir, dir.c_str(), dir.size() + 1);
        st.slot = &sl;
        break;
      }
  } catch (...) {
    st.key.clear();
    st.release();
    throw;
  }
}

OutputClaim::~OutputClaim() {
  if (s_) s_->release();
}

OutputClaim::OutputClaim(OutputClaim&&) noexcept = default;

OutputClaim claim_output_dir(const std::string& dir, const std::string& command_line) { return OutputClaim(dir, command_line); }

void install_signal_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM}) ::sigaction(sig, &sa, nullptr);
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
