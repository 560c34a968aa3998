#include "dfcont/analysis/steps.hpp"

namespace dfcont::analysis {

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

}  // namespace dfcont::analysis
