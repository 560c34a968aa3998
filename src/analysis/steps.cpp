#include "dfcont/analysis/steps.hpp"

#include <algorithm>
#include <cmath>

#include "dfcont/error.hpp"
#include "dfcont/io/progress.hpp"
#include "dfcont/io/text.hpp"

namespace dfcont::analysis {

void report_points(core::Options& opt, bool quiet, const std::string& label,
                   std::function<std::string(const core::VectorXd&)> where) {
  if (quiet) return;
  auto bar = std::make_shared<io::Progress>(label + " (of the point budget per direction)", opt.max_points, quiet);
  opt.on_point = [bar, where = std::move(where)](const core::VectorXd& x, std::size_t n) {
    bar->step(static_cast<int>(n), where(x));
  };
}

core::Options read_steps(io::CaseConfig& cfg, const std::string& section, core::Options o) {
  const std::string s = section + ".";
  o.h0 = cfg.num(s + "h0", o.h0);
  o.hmin = cfg.num(s + "hmin", o.hmin);
  o.hmax = cfg.num(s + "hmax", o.hmax);
  o.tol = cfg.num(s + "tol", o.tol);
  o.max_points = cfg.integer(s + "max_points", o.max_points);
  cfg.require(o.h0 > 0, s + "h0", o.h0, "must be > 0");
  cfg.require(o.hmin > 0 && o.hmin <= o.h0, s + "hmin", o.hmin, "must be in (0, h0]");
  cfg.require(o.hmax >= o.h0, s + "hmax", o.hmax, "must be >= h0");
  cfg.require(o.tol > 0 && o.tol < 1e-3, s + "tol", o.tol, "must be in (0, 1e-3)");
  cfg.require(o.max_points >= 2 && o.max_points <= core::Options::kMaxPoints, s + "max_points", o.max_points,
              "must be in [2, " + std::to_string(core::Options::kMaxPoints) + "]");
  return o;
}

int read_dof(io::CaseConfig& cfg, const std::string& key, const std::vector<std::string>& dofs, int def) {
  const std::string t = cfg.text(key, std::to_string(def));
  const auto it = std::find(dofs.begin(), dofs.end(), t);
  if (it != dofs.end()) return static_cast<int>(it - dofs.begin());
  double v = 0.0;
  if (io::parse_double(t, v) && v == std::floor(v) && v >= 0 && v < static_cast<double>(dofs.size())) return static_cast<int>(v);
  std::string list;
  for (const auto& d : dofs) list += (list.empty() ? "" : ", ") + d;
  throw Error(cfg.where() + ": key '" + key + "' = '" + io::shown(t) + "' is not a DOF (a name of " + list +
              ", or its 0-based index)");
}

std::optional<problems::HarmonicSetup> read_harmonics(io::CaseConfig& cfg, const std::string& section) {
  const std::string s = section + ".";
  const int H = cfg.integer(s + "harmonics", 0), N = cfg.integer(s + "samples", 0);
  cfg.require(H >= 0 && H <= 200, s + "harmonics", H, "must be in [0, 200] (0: describing functions)");
  cfg.require(N == 0 || (H > 0 && N >= 2 * H + 1 && N <= 65536), s + "samples", N,
              "must be 0 (default) or in [2 harmonics + 1, 65536], with harmonics > 0");
  if (H == 0) return std::nullopt;
  problems::HarmonicSetup h;
  h.harmonics = H;
  h.samples = N;
  return h;
}

}  // namespace dfcont::analysis
