#include "dfcont/analysis/design.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include "dfcont/core/fold_problem.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/text.hpp"
#include "dfcont/models/expressions.hpp"
#include "dfcont/optimize/constrained_min.hpp"

namespace dfcont::analysis {

using core::VectorXd;
using problems::LimitCycle;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double number(const std::string& s, const std::string& what) {
  double v = 0.0;
  if (!io::parse_double(s, v) || !std::isfinite(v)) throw Error(what + ": '" + io::shown(io::trim(s)) + "' is not a number");
  return v;
}

// Splits at `sep` outside brackets.
std::vector<std::string> split_outside_brackets(const std::string& text, char sep) {
  std::vector<std::string> parts(1);
  int depth = 0;
  for (char c : text) {
    depth += c == '[' || c == '(' ? 1 : c == ']' || c == ')' ? -1 : 0;
    if (c == sep && depth == 0)
      parts.emplace_back();
    else
      parts.back() += c;
  }
  return parts;
}

// The pieces of `text` between occurrences of `op`.
std::vector<std::string> split_at(const std::string& text, const std::string& op) {
  std::vector<std::string> parts;
  std::size_t from = 0, at;
  while ((at = text.find(op, from)) != std::string::npos) {
    parts.push_back(text.substr(from, at - from));
    from = at + op.size();
  }
  parts.push_back(text.substr(from));
  return parts;
}

bool is_number(const std::string& s) {
  double v;
  return io::parse_double(s, v);
}

}  // namespace

DesignVariable parse_vary(const std::string& text, const std::string& what) {
  const std::string where = what + " '" + io::shown(io::trim(text)) + "'";
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw Error(where + ": expected NAME=[LO,HI]");
  DesignVariable v;
  v.name = io::trim(text.substr(0, eq));
  if (!io::is_name(v.name)) throw Error(where + ": '" + io::shown(v.name) + "' is not a parameter name");
  std::string range = io::trim(text.substr(eq + 1));
  if (range.size() >= 2 && range.front() == '[' && range.back() == ']') range = range.substr(1, range.size() - 2);
  const std::vector<double> lh = io::parse_number_list(range, where);
  if (lh.size() != 2) throw Error(where + ": expected two numbers LO,HI");
  v.lo = lh[0], v.hi = lh[1];
  if (!(v.lo < v.hi)) throw Error(where + ": LO = " + fmt(v.lo) + " must be below HI = " + fmt(v.hi));
  return v;
}

DesignConstraint parse_constraint(const std::string& text, const std::string& what) {
  const std::string t = io::trim(text), where = what + " '" + io::shown(t) + "'";
  const bool le = t.find("<=") != std::string::npos, ge = t.find(">=") != std::string::npos;
  if (le == ge) throw Error(where + ": expected EXPR <= VALUE, EXPR >= VALUE or LO <= EXPR <= HI");
  std::vector<std::string> p = split_at(t, le ? "<=" : ">=");
  if (ge) std::reverse(p.begin(), p.end());  // a >= b >= c is c <= b <= a
  for (auto& s : p) s = io::trim(s);
  DesignConstraint c{t, "", -kInf, kInf};
  if (p.size() == 3 && is_number(p[0]) && is_number(p[2])) {
    c.lo = number(p[0], where), c.expression = p[1], c.hi = number(p[2], where);
  } else if (p.size() == 2 && is_number(p[1]) && !is_number(p[0])) {
    c.expression = p[0], c.hi = number(p[1], where);
  } else if (p.size() == 2 && is_number(p[0]) && !is_number(p[1])) {
    c.lo = number(p[0], where), c.expression = p[1];
  } else {
    throw Error(where + ": one side of each comparison must be a number (EXPR <= VALUE, LO <= EXPR <= HI)");
  }
  if (c.expression.empty()) throw Error(where + ": the expression is empty");
  if (!(c.lo < c.hi)) throw Error(where + ": the lower side " + fmt(c.lo) + " must be below the upper " + fmt(c.hi));
  return c;
}

std::vector<DesignVariable> parse_vary_list(const std::string& text, const std::string& what) {
  std::vector<DesignVariable> v;
  if (io::trim(text).empty()) return v;
  for (const std::string& s : split_outside_brackets(text, ',')) {
    v.push_back(parse_vary(s, what));
    for (std::size_t i = 0; i + 1 < v.size(); ++i)
      if (v[i].name == v.back().name) throw Error(what + ": '" + v.back().name + "' is varied twice");
  }
  return v;
}

std::vector<DesignConstraint> parse_constraint_list(const std::string& text, const std::string& what) {
  std::vector<DesignConstraint> c;
  if (io::trim(text).empty()) return c;
  for (const std::string& s : split_at(text, ";")) c.push_back(parse_constraint(s, what));
  return c;
}

DesignOptions DesignOptions::read(io::CaseConfig& cfg) {
  DesignOptions d;
  d.maximize = cfg.choice("optimize.goal", {"maximize", "minimize"}, "maximize") == "maximize";
  d.objective = cfg.choice("optimize.objective", {"nonlinear_critical_speed"}, "nonlinear_critical_speed");
  d.vary = parse_vary_list(cfg.text("optimize.vary", ""), cfg.where() + ": key 'optimize.vary'");
  d.constraints = parse_constraint_list(cfg.text("optimize.constraints", ""), cfg.where() + ": key 'optimize.constraints'");
  d.tol = cfg.num("optimize.tol", 1e-8);
  cfg.require(d.tol > 0 && d.tol < 1, "optimize.tol", d.tol, "must be in (0, 1)");
  d.max_iter = cfg.integer("optimize.max_iter", 200);
  cfg.require(d.max_iter >= 1, "optimize.max_iter", d.max_iter, "must be >= 1");
  return d;
}

namespace {

// The user's inequalities as functions of the fold problem's unknowns: each expression reads the
// fold's recorded columns (speed, amplitude, frequency_hz, amp_/phase_deg_ per DOF, the varied
// parameters) and every other model parameter at its current value.
class ConstraintSet {
 public:
  ConstraintSet(const core::FoldProblem& fp, const LimitCycle& lc, const std::vector<DesignConstraint>& cs)
      : fp_(fp), lc_(lc) {
    for (const auto& c : fp.columns()) {
      columns_.push_back(c.name);
      table_.declare(c.name, "result", "optimize");
    }
    for (const auto& name : lc.parameters())
      if (!table_.has(name)) {
        table_.declare(name, "parameter", "optimize");
        params_.push_back(name);
      }
    for (const auto& c : cs) {
      exprs_.push_back(std::make_unique<models::Expression>(table_, c.expression, "optimize: constraint '" + c.text + "'"));
      for (const auto& u : exprs_.back()->uses())
        if (!table_.has(u))
          throw Error("optimize: constraint '" + c.text + "' reads '" + u + "', which is neither a model parameter nor a result (" +
                      table_.names("result") + ")");
    }
  }
  std::vector<optimize::Inequality> inequalities(const std::vector<DesignConstraint>& cs) {
    std::vector<optimize::Inequality> v;
    for (std::size_t i = 0; i < cs.size(); ++i)
      v.push_back({cs[i].text, [this, i](const VectorXd& x) { return value(i, x); }, cs[i].lo, cs[i].hi});
    return v;
  }
  double value(std::size_t i, const VectorXd& x) {
    std::vector<double> row;
    fp_.record(x, row);  // moves the limit cycle's model to x's parameters
    for (std::size_t j = 0; j < columns_.size(); ++j) table_.slot(columns_[j]) = row[j];
    for (const auto& p : params_) table_.slot(p) = lc_.parameter(p);
    return exprs_[i]->value();
  }

 private:
  const core::FoldProblem& fp_;
  const LimitCycle& lc_;
  models::SymbolTable table_;
  std::vector<std::string> columns_, params_;
  std::vector<std::unique_ptr<models::Expression>> exprs_;
};

// The case's model with each varied parameter clamped into its range (an error names a
// parameter the model lacks or the continuation parameter).
model::Model start_design(const model::Model& m, const DesignOptions& d) {
  if (d.objective != "nonlinear_critical_speed")
    throw Error("optimize: objective '" + d.objective + "' is not known (nonlinear_critical_speed)");
  if (d.vary.empty()) throw Error("optimize: nothing to vary (give --vary NAME=[LO,HI] or [optimize] vary)");
  model::Model s = m;
  for (const auto& v : d.vary) {
    if (v.name == m.parameter())
      throw Error("optimize: '" + v.name + "' is the continuation parameter, whose fold is the objective; vary other parameters");
    if (!m.parameters().has(v.name))
      throw Error("optimize: model '" + m.name() + "' has no parameter '" + v.name + "' (parameters: " + m.parameters().names() + ")");
    const double q = m.parameters().get(v.name), c = std::clamp(q, v.lo, v.hi);
    if (c != q) s = s.with(v.name, c);
  }
  return s;
}

double critical_speed(const model::Model& m, const HuntingOptions& o) {
  HuntingOptions q = o;
  q.quiet = true;
  const core::BranchRecord r = trace_hunting(m, q);
  const auto* s = r.result("nonlinear_critical_speed");
  return s && s->value ? *s->value : std::numeric_limits<double>::quiet_NaN();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : "; ") + e;
  return s;
}

}  // namespace

core::BranchRecord optimize_design(const model::Model& m0, const HuntingOptions& o, const DesignOptions& d) {
  const model::Model m = start_design(m0, d);
  HuntingOptions quiet = o;
  quiet.quiet = true;
  const core::BranchRecord locus = trace_hunting(m, quiet);
  const core::Row* fold = lowest_fold(locus, m);
  const auto* ncs = locus.result("nonlinear_critical_speed");
  if (!fold)
    throw Error("optimize: the hunting locus of the start design has no fold (" +
                (ncs && ncs->value ? "its lowest speed " + fmt(*ncs->value) + " is a branch end" : ncs ? ncs->note : "") +
                "): the nonlinear critical speed is not a fold to follow");
  const std::string par = m.parameter();
  const double v_fold = fold->values[static_cast<std::size_t>(locus.column(par))];
  if (ncs && ncs->value && v_fold > *ncs->value * (1 + 1e-6))
    throw Error("optimize: the start design's nonlinear critical speed " + fmt(*ncs->value) +
                " is a branch end, not its lowest fold (" + fmt(v_fold) + "): widen [hunting] p_min, A_min or A_max");

  LimitCycle lc(m, o.ref_dof);
  lc.set_reference(fold->x);
  std::vector<std::string> names, units;
  for (const auto& v : d.vary) names.push_back(v.name), units.push_back(m.parameters().at(v.name).unit);
  core::FoldProblem fp(lc, lc.ip(), names, units);
  const VectorXd x0 = fp.start(fold->x);
  fp.set_reference(x0);
  std::vector<core::Bound> bounds;
  for (int i = 0; i < fp.k(); ++i) bounds.push_back({fp.index_second(i), d.vary[static_cast<std::size_t>(i)].lo, d.vary[static_cast<std::size_t>(i)].hi, names[static_cast<std::size_t>(i)]});
  const double w0 = x0(lc.iw());
  bounds.push_back({lc.ip(), o.p_min, o.p_max, par});
  bounds.push_back({lc.iA(), o.A_min > 0 ? o.A_min : 1e-3 * o.A_max, o.A_max, "amplitude"});
  bounds.push_back({lc.iw(), 0.2 * w0, 5.0 * w0, "frequency"});  // keeps Ipopt on this limit cycle family
  ConstraintSet cs(fp, lc, d.constraints);
  // Each constraint at the start design, before Ipopt: one that is infinite or NaN there (its
  // expression throws, naming it) has no gradient to follow, and Ipopt failed on it without a word.
  for (std::size_t i = 0; i < d.constraints.size(); ++i) (void)cs.value(i, x0);

  optimize::MinimizeOptions mo;
  mo.tol = d.tol;
  mo.constraint_tol = std::max(o.steps.tol, 1e-9);  // the fold row comes from the Jacobian's differences
  mo.max_iter = d.max_iter;
  mo.maximize = d.maximize;
  if (!d.quiet)
    mo.on_iterate = [&](const optimize::Iterate& it) {
      std::cerr << "optimize: iteration " << it.iteration << ": " << par << " = " << fmt(it.x(lc.ip()))
                << ", infeasibility " << fmt(it.primal_infeasibility) << "\n";
    };
  const optimize::MinimizeResult res = optimize::extremum(fp, x0, lc.ip(), bounds, mo, cs.inequalities(d.constraints));

  core::BranchRecord r = core::make_record(fp, "optimize", m.name(), m.units(), "iterations", "iterations", mo.constraint_tol);
  r.columns.insert(r.columns.begin(), {{"iteration", ""}, {"primal_infeasibility", ""}, {"dual_infeasibility", ""}});
  auto add_row = [&](const VectorXd& x, std::string label, int it, double pr, double du, double residual) {
    core::Row row;
    row.label = std::move(label);
    row.x = x;
    row.residual = residual;
    row.values = {double(it), pr, du};
    std::vector<double> rec;
    fp.record(x, rec);
    row.values.insert(row.values.end(), rec.begin(), rec.end());
    r.rows.push_back(std::move(row));
  };
  VectorXd F;
  fp.residual(x0, F);
  add_row(x0, "start", 0, F.lpNorm<Eigen::Infinity>(), std::numeric_limits<double>::quiet_NaN(), F.lpNorm<Eigen::Infinity>());
  for (const auto& it : res.iterates) add_row(it.x, "", it.iteration, it.primal_infeasibility, it.dual_infeasibility, it.primal_infeasibility);
  core::BranchInfo b;
  b.description = "Ipopt on the fold surface, from the lowest fold at the start design";
  b.stop_reason = res.status;
  r.branches.push_back(b);
  r.plot = {"Nonlinear critical speed over Ipopt's iterations: " + m.name(), "iteration", par, {}, false, false, "", "", {}};

  const std::string pu = lc.layout()[lc.ip()].unit;
  r.set("start_nonlinear_critical_speed", v_fold, pu);
  for (std::size_t i = 0; i < names.size(); ++i) r.set("start_" + names[i], x0(fp.index_second(static_cast<int>(i))), units[i]);
  if (res.x.size() == 0) {
    r.branches[0].rows = r.rows.size();
    r.set("status", std::nullopt, "", "failed: " + res.status);
    r.set("nonlinear_critical_speed", std::nullopt, pu, "Ipopt returned no point: " + res.status);
    return r;
  }
  fp.residual(res.x, F);
  add_row(res.x, "optimum", res.iterations, F.lpNorm<Eigen::Infinity>(), res.kkt.stationarity, res.residual);
  r.branches[0].rows = r.rows.size();
  const double v_opt = res.x(lc.ip());
  model::Model best = m;
  for (std::size_t i = 0; i < names.size(); ++i) best = best.with(names[i], res.x(fp.index_second(static_cast<int>(i))));
  const double v_re = critical_speed(best, o);
  const double gap = std::fabs(v_re - v_opt) / std::fabs(v_opt);
  r.set("nonlinear_critical_speed", v_opt, pu, d.maximize ? "maximum over the design parameters" : "minimum over the design parameters");
  for (std::size_t i = 0; i < names.size(); ++i) r.set(names[i], res.x(fp.index_second(static_cast<int>(i))), units[i]);
  r.set("amplitude", res.x(lc.iA()), m.dof_unit(o.ref_dof));
  r.set("frequency_hz", res.x(lc.iw()) / (2 * std::acos(-1.0)), "Hz");
  for (std::size_t i = 0; i < d.constraints.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    r.set("constraint " + d.constraints[i].text,
          k < res.inequality_values.size() ? std::optional<double>(res.inequality_values(k)) : std::nullopt, "",
          k < res.inequality_values.size() ? "" : "not evaluated at the answer (its KKT check failed)");
  }
  r.set("retraced_nonlinear_critical_speed", v_re, pu, "the hunting locus traced again at the optimum design");
  r.set("retrace_relative_difference", gap);
  r.set("kkt_stationarity", res.kkt.stationarity, "", "gradient of the Lagrangian, Ipopt's scaled unknowns");
  r.set("kkt_feasibility", res.kkt.feasibility);
  r.set("kkt_complementarity", res.kkt.complementarity);
  r.set("kkt_multiplier_sign", res.kkt.sign, "", "largest multiplier of the wrong sign");
  r.set("ipopt_kkt_error", res.ipopt_kkt_error, "", "Ipopt's overall NLP error (scaled)");
  r.set("ipopt_tol", d.tol);
  r.set("iterations", res.iterations);
  r.set("residual", res.residual, "", "max |F| of the DF and fold equations at the optimum");
  r.set("active", std::nullopt, "", res.active.empty() ? "none" : join(res.active));
  std::string status = res.ok ? "ok: " + res.status : "failed: " + res.status;
  if (res.ok && !(gap <= 1e-6))
    status = "failed: Ipopt's fold at " + fmt(v_opt) + " is not the lowest fold of the locus retraced at the optimum (" + fmt(v_re) + ")";
  r.set("status", std::nullopt, "", status);
  return r;
}

}  // namespace dfcont::analysis
