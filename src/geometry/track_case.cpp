#include "dfcont/geometry/track_case.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <future>
#include <mutex>
#include <sstream>

#include "dfcont/elements/catalog.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/text.hpp"

namespace dfcont::geometry {

double per_mm(const std::string& unit, const std::string& what) {
  static const std::map<std::string, double> f = {{"mm", 1.0}, {"m", 1e-3}, {"in", 1.0 / 25.4}, {"ft", 1.0 / 304.8}};
  const auto it = f.find(unit);
  if (it == f.end()) throw Error(what + " = '" + unit + "': the length unit must be mm, m, in or ft");
  return it->second;
}

namespace {

// `profile` is a built-in name or a point table (relative to the case file).
Profile read_named_profile(io::CaseConfig& cfg, const std::string& section, const std::string& key, bool rail,
                           const std::string& fallback = "") {
  const std::string name = fallback.empty() ? cfg.text(section + "." + key) : cfg.text(section + "." + key, fallback);
  const double step = cfg.num(section + ".step", 0.1);
  // Below 0.01 mm the sampling is finer than any profile's tolerance and only costs memory.
  cfg.require(step >= 0.01 && step <= 1.0, section + ".step", step, "must be in [0.01, 1] mm");
  const Orientation o{cfg.flag(section + ".z_down", false), cfg.flag(section + ".mirror", false)};
  if (name == (rail ? "uic60" : "s1002")) return rail ? uic60_rail(step) : s1002_wheel(step);
  if (name == "s1002" || name == "uic60")
    throw Error(cfg.where() + ": key '" + section + "." + key + "' = '" + name + "': " + name + " is a " +
                (rail ? "wheel" : "rail") + " profile");
  try {
    return read_profile(elements::resolve_data_path(name, cfg.dir()), o, rail);
  } catch (const Error& e) {
    throw Error(cfg.where() + ": key '" + section + "." + key + "' = '" + name + "': " + e.what());
  }
}

}  // namespace

TrackCase read_track_case(io::CaseConfig& cfg) {
  TrackCase c;
  TrackSetup& s = c.setup;
  const std::string wheel = cfg.text("wheel.profile");
  s.wheel_left = read_named_profile(cfg, "wheel", "profile", false);
  s.wheel_right = read_named_profile(cfg, "wheel", "profile_right", false, wheel);
  s.r0_left = cfg.num("wheel.r0");
  s.r0_right = cfg.num("wheel.r0_right", s.r0_left);
  // A wheel is larger than its own profile: a smaller tape-circle radius gives negative rolling
  // radii somewhere on the tread (r0 = 1e-9 mm ran, exit 0).
  auto depth = [](const Profile& p) { return *std::max_element(p.z.begin(), p.z.end()) - *std::min_element(p.z.begin(), p.z.end()); };
  cfg.require(s.r0_left > depth(s.wheel_left), "wheel.r0", s.r0_left,
              "mm must exceed the wheel profile's height range (" + fmt(depth(s.wheel_left)) + " mm)");
  cfg.require(s.r0_right > depth(s.wheel_right), "wheel.r0_right", s.r0_right,
              "mm must exceed the right wheel profile's height range (" + fmt(depth(s.wheel_right)) + " mm)");
  const Profile rail = read_named_profile(cfg, "rail", "profile", true);
  const double incl = cfg.num("rail.inclination", 0.0);
  cfg.require(std::fabs(incl) < 0.2, "rail.inclination", incl, "must be a slope below 0.2 (1:40 is 0.025)");
  s.rail_left = s.rail_right = incl == 0.0 ? rail : inclined(rail, incl);
  s.gauge = cfg.num("track.gauge");
  s.gauge_height = cfg.num("track.gauge_height", 14.0);
  s.flange_back = cfg.num("track.flange_back");
  s.tape_offset = cfg.num("track.tape_offset", 70.0);
  s.roll = cfg.flag("track.roll", true);
  s.yaw = cfg.num("track.yaw", 0.0);
  s.yaw_per_mm = cfg.num("track.yaw_per_mm", 0.0);
  cfg.require(std::fabs(s.yaw) < 0.1, "track.yaw", s.yaw, "must be below 0.1 rad");
  cfg.require(std::fabs(s.yaw_per_mm) < 0.01, "track.yaw_per_mm", s.yaw_per_mm, "must be below 0.01 rad/mm");
  cfg.require(s.gauge > 0.0, "track.gauge", s.gauge, "must be > 0 mm");
  cfg.require(s.gauge_height >= 0.0, "track.gauge_height", s.gauge_height, "must be >= 0 mm");
  cfg.require(s.flange_back > 0.0 && s.flange_back < s.gauge, "track.flange_back", s.flange_back,
              "must be > 0 and below the gauge");
  s.two_point_tol = cfg.num("table.two_point_tol", 0.01);
  cfg.require(s.two_point_tol > 0.0, "table.two_point_tol", s.two_point_tol, "must be > 0 mm");
  const double lo = cfg.num("table.y_min", -10.0), hi = cfg.num("table.y_max", 10.0);
  const int n = cfg.integer("table.points", 201);
  cfg.require(hi > lo, "table.y_max", hi, "must exceed table.y_min");
  cfg.require(n >= 3 && n <= 100000, "table.points", n, "must be in [3, 100000]");
  for (int i = 0; i < n; ++i) c.y.push_back((lo * (n - 1 - i) + hi * i) / (n - 1));  // 6.3, not 6.300000000000001
  c.amplitudes = cfg.list("table.amplitudes", std::vector<double>{});
  if (c.amplitudes.empty())
    for (int i = 0; i <= 65; ++i) c.amplitudes.push_back(1.0 + 0.1 * i);  // EN 15302: 1 to 7.5 mm
  for (double A : c.amplitudes) cfg.require(A > 0.0, "table.amplitudes", A, "must be > 0 mm");
  c.unit = cfg.text("table.unit", "mm");
  per_mm(c.unit, cfg.where() + ": key 'table.unit'");
  c.description = s.wheel_left.source + " wheels on " + s.rail_left.source + ", gauge " + fmt(s.gauge) +
                  " mm, flange back " + fmt(s.flange_back) + " mm, r0 " + fmt(s.r0_left) + " mm" +
                  (s.roll ? "" : ", wheelset kept level") +
                  (s.yaw != 0.0 || s.yaw_per_mm != 0.0 ? ", yaw " + fmt(s.yaw) + " + " + fmt(s.yaw_per_mm) + " y rad" : "");
  return c;
}

io::Table contact_table(const std::vector<ContactState>& states, const std::string& unit, const std::string& source) {
  const double k = per_mm(unit, source + ": unit");
  io::Table t;
  t.source = source;
  t.names = {"y", "dr", "ddelta", "phi"};
  t.columns.assign(4, {});
  t.text.assign(4, {});
  for (const auto& s : states) {
    t.columns[0].push_back(k * s.y);
    t.columns[1].push_back(k * s.dr());
    t.columns[2].push_back(s.left.angle - s.right.angle);
    t.columns[3].push_back(s.roll);
  }
  return t;
}

const io::Table& contact_table_for(const std::string& path, const std::string& unit,
                                   const std::vector<std::string>& overrides) {
  static std::mutex m;
  static std::map<std::string, std::shared_future<io::Table>> cache;
  const auto text = io::read_file(path, io::kMaxCaseBytes, "geometry case " + path);
  if (!text) throw Error(path + ": cannot open geometry case");
  std::string key = path + "\n" + unit + "\n" + *text;
  for (const auto& o : overrides) key += "\n" + o;
  std::promise<io::Table> made;
  std::shared_future<io::Table> table;
  bool mine = false;
  {
    std::lock_guard<std::mutex> lock(m);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, made.get_future().share()).first, mine = true;
    table = it->second;
  }
  if (!mine) return table.get();  // made by another call (waits while it is being made)
  try {
    io::CaseConfig cfg(path, overrides);
    const TrackCase c = read_track_case(cfg);
    cfg.finish();
    const ContactGeometry g(c.setup);
    made.set_value(contact_table(g.table(c.y), unit.empty() ? c.unit : unit, path));
  } catch (...) {
    made.set_exception(std::current_exception());
    std::lock_guard<std::mutex> lock(m);
    cache.erase(key);  // a later call tries again (and reports the error itself)
    throw;
  }
  return table.get();
}

}  // namespace dfcont::geometry
