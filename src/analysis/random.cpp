#include "dfcont/analysis/random.hpp"
#include "dfcont/analysis/steps.hpp"
#include "dfcont/io/progress.hpp"

#include <algorithm>
#include <cctype>
#include <memory>
#include <cmath>
#include <complex>
#include <cstdio>
#include <iostream>

#include "dfcont/core/continuation.hpp"
#include "dfcont/error.hpp"
#include "dfcont/models/track_spectra.hpp"

namespace dfcont::analysis {

using problems::RandomInput;

double track_class_K(int c) {
  switch (c) {
    case 4: return 9.9e-5;
    case 5: return 2.47e-5;
    case 6: return 1.1e-5;
    default: throw Error("track class " + std::to_string(c) + " has no roughness value (classes 4, 5, 6; seed 7.3)");
  }
}

RandomOptions RandomOptions::read(io::CaseConfig& cfg, const model::Model& m) {
  RandomOptions o;
  const std::string k = "random.";
  const std::string kind = cfg.choice(k + "input", {"white", "track", "erri_b176", "fra"});
  o.input.kind = kind == "white" ? RandomInput::Kind::white
                 : kind == "track" ? RandomInput::Kind::track : RandomInput::Kind::spatial;
  if (kind == "erri_b176" || kind == "fra") {
    // Spatial spectra in SI converted to the model's length unit (metres per unit).
    const double metres = cfg.num(k + "length_unit_m");
    std::function<double(double)> S;
    if (kind == "erri_b176") {
      const models::ErriB176 e = models::erri_b176(cfg.choice(k + "level", {"high", "low"}, "high"),
                                                  cfg.choice(k + "direction", {"lateral", "vertical"}, "lateral"));
      o.input.spatial_cuts = {e.Omega_r * metres, e.Omega_c * metres};
      S = e;
    } else {
      models::FraClass f = models::fra_class(cfg.integer(k + "class"),
                                            cfg.choice(k + "direction", {"alignment", "profile"}, "alignment"));
      f.Omega_min = cfg.num(k + "Omega_min");  // rad/m
      o.input.spatial_cuts = {f.Omega_min * metres, f.Omega_c * metres};
      S = f;
    }
    o.input.spatial = models::in_model_units(S, metres);
  } else if (o.input.kind == RandomInput::Kind::white) {
    o.input.Q = cfg.num(k + "Q");
  } else {
    const int cls = cfg.integer(k + "class", 0);
    o.input.K = cls ? track_class_K(cls) : cfg.num(k + "K");
    o.input.w0 = cfg.num(k + "w0");
  }
  o.input.shape = cfg.list(k + "shape", std::vector<double>(static_cast<std::size_t>(m.ni()), 1.0));
  const std::string h = cfg.choice(k + "hysteresis", {"narrowband", "auxiliary"}, "narrowband");
  o.hysteresis = h == "auxiliary" ? problems::Hysteresis::auxiliary : problems::Hysteresis::narrowband;
  o.substitution = cfg.choice(k + "solver", {"newton", "substitution"}, "newton") == "substitution";
  o.psd_w_min = cfg.num(k + "psd_w_min", o.psd_w_min);
  o.psd_w_max = cfg.num(k + "psd_w_max", o.psd_w_max);
  o.psd_points = cfg.integer(k + "psd_points", o.psd_points);
  o.rel_tol = cfg.num(k + "rel_tol", o.rel_tol);
  o.rms_band = cfg.list(k + "rms_band", std::vector<double>{});
  o.input_units = cfg.text(k + "input_units", o.input_units);
  o.mc_samples = cfg.integer(k + "mc_samples", o.mc_samples);
  o.mc_duration = cfg.num(k + "mc_duration", o.mc_duration);
  o.mc_step = cfg.num(k + "mc_step", o.mc_step);
  o.mc_seed = cfg.integer(k + "mc_seed", static_cast<int>(o.mc_seed));
  auto need = [&](bool ok, const std::string& key, double v, const char* what) { cfg.require(ok, "random." + key, v, what); };
  if (o.input.kind == RandomInput::Kind::white) need(o.input.Q > 0, "Q", o.input.Q, "must be > 0");
  else if (o.input.kind == RandomInput::Kind::track) {
    need(o.input.K > 0, "K", o.input.K, "must be > 0");
    need(o.input.w0 > 0, "w0", o.input.w0, "must be > 0 (w0 = 0 is not a stationary process)");
  }
  need(static_cast<int>(o.input.shape.size()) == m.ni(), "shape", double(o.input.shape.size()), "entries: one per input");
  need(o.psd_w_min > 0 && o.psd_w_max > o.psd_w_min, "psd_w_max", o.psd_w_max, "must exceed psd_w_min > 0");
  need(o.psd_points >= 2 && o.psd_points <= 1000000, "psd_points", o.psd_points, "must be in [2, 1000000]");
  if (!o.rms_band.empty()) {
    need(o.rms_band.size() == 2, "rms_band", double(o.rms_band.size()), "entries: give lo, hi in rad/s");
    need(o.rms_band[0] >= 0 && o.rms_band[1] > o.rms_band[0] && std::isfinite(o.rms_band[1]), "rms_band", o.rms_band[1],
         "must be a finite hi above lo >= 0 (rad/s)");
  }
  need(o.rel_tol >= 1e-14 && o.rel_tol <= 1e-3, "rel_tol", o.rel_tol, "must be in [1e-14, 1e-3]");
  need(o.mc_samples >= 2 && o.mc_samples <= 1000000, "mc_samples", o.mc_samples, "must be in [2, 1000000]");
  need(o.mc_duration > 0 && std::isfinite(o.mc_duration), "mc_duration", o.mc_duration, "must be finite and > 0");
  need(o.mc_step > 0 && o.mc_step < o.mc_duration, "mc_step", o.mc_step, "must be in (0, mc_duration)");
  // A path holds its noise knots (transient 0.1 mc_duration included) in memory, and validate
  // integrates knot to knot on every path.
  const double knots = 1.1 * o.mc_duration / o.mc_step;
  cfg.require_affordable(k + "mc_duration", o.mc_duration, knots * 8e-6, 400.0,
                         "MB of noise knots per Monte Carlo path (1.1 mc_duration / mc_step x 8 bytes; default 0.22)");
  cfg.require_affordable(k + "mc_samples", o.mc_samples, knots * o.mc_samples, 2e8,
                         "knot-to-knot steps of the Monte Carlo (mc_samples x 1.1 mc_duration / mc_step; default 2.2e5)");
  need(o.mc_seed >= 0, "mc_seed", double(o.mc_seed), "must be >= 0");
  return o;
}

namespace {
// Progress of a fixed-point solve: how far the log residual has come from its start toward the
// tolerance, in per cent, with the iteration and residual.
void report_iterations(problems::RandomResponse& rr, const std::string& label, bool quiet, double tol) {
  auto bar = std::make_shared<io::Progress>(label + " (log residual from start to tolerance, %)", 100, quiet);
  auto r0 = std::make_shared<double>(0.0);
  rr.set_on_iteration([bar, r0, tol](int it, double res) {
    if (it == 0) *r0 = res;
    const double f = *r0 > tol && res > tol ? std::log(*r0 / res) / std::log(*r0 / tol) : 1.0;
    char r[24];
    std::snprintf(r, sizeof r, "%.2g", res);
    bar->step(std::clamp(static_cast<int>(100 * f), 0, 99), "iteration " + std::to_string(it) + ", residual " + r);
  });
}
std::string eigenvalue_text(std::complex<double> e) {
  return fmt(e.real()) + (e.imag() >= 0 ? " + " : " - ") + fmt(std::fabs(e.imag())) + "j";
}
// The unknowns held at their floor, for the summary's note and the log.
std::string held_note(const RandomResult& res, const problems::RandomResponse::Solution& s, bool frequency_domain) {
  if (s.held.empty()) return "";
  std::string names;
  for (int i : s.held) names += (names.empty() ? "" : ", ") + res.unknowns[static_cast<std::size_t>(i)].label;
  return "held at " + fmt(problems::RandomResponse::held_fraction(frequency_domain)) + " of their start (a friction element that stays stuck: its Gaussian gain grows without "
         "bound and the sigma it yields stays below the one assumed): " + names;
}

}  // namespace

RandomResult random_response(const model::Model& m, const RandomOptions& o) {
  // The fixed point starts from the small-amplitude linear model; an undamped or unstable one
  // has no stationary response, and the frequency integrals would only find that out slowly.
  const auto ev = model::eigenvalues(model::state_matrix(m.at(m.parameter_value()), 0.0, model::linear_gains(m)));
  const bool friction = std::any_of(m.elements.begin(), m.elements.end(),
                                    [](const auto& e) { return e.element->coulomb_level() > 0.0; });
  const bool stuck_start = !(ev.front().real() < 0.0) && friction;
  if (stuck_start && !o.quiet)
    std::cerr << "random: the friction-free linear model is not asymptotically stable (eigenvalue "
              << eigenvalue_text(ev.front()) << "): the fixed point starts with the friction stuck\n";
  if (!(ev.front().real() < 0.0) && !friction)
    throw Error("random response of model '" + m.name() + "': the linear model at " + m.parameter() + " = " +
                fmt(m.parameter_value()) + " is not asymptotically stable (eigenvalue " + eigenvalue_text(ev.front()) +
                "): a stationary random response needs damping");
  RandomResult r;
  problems::RandomResponse rr(m, o.input, o.hysteresis);
  rr.set_rel_tol(o.rel_tol);
  rr.set_stuck_start(stuck_start);
  r.unknowns = rr.unknowns();
  // Substitution contracts slowly (factor ~0.9 for the Duffing case): give it room.
  const int max_iter = o.substitution ? 2000 : 100;
  // The frequency-domain sigmas are integrals known to rel_tol: their fixed point cannot be
  // resolved much below that.
  const double tol = std::max(1e-12, 10.0 * o.rel_tol);
  report_iterations(rr, "random: frequency-domain fixed point", o.quiet, tol);
  r.frequency = rr.solve(true, o.substitution, tol, max_iter);
  if (o.input.kind == RandomInput::Kind::spatial) {
    r.lyapunov.why = "not run: a spatial spectrum has no finite shaping filter here";
  } else if (rr.delay_free()) {
    report_iterations(rr, "random: Lyapunov fixed point", o.quiet, 1e-12);
    r.lyapunov = rr.solve(false, o.substitution, 1e-12, max_iter);
    r.lyapunov_run = true;
  } else {
    r.lyapunov.why = "not run: the inputs have time delays (the state-space form has none)";
  }
  if (!r.frequency.converged)
    throw Error("random response of model '" + m.name() + "': the frequency-domain fixed point did not converge (" +
                r.frequency.why + ")");
  if (const auto at = rr.unstable_mode(r.frequency.sigma))
    throw Error("random response of model '" + m.name() + "': at the fixed point the statistically linearized system is "
                "unstable (eigenvalue " + eigenvalue_text(*at) + "): it has no stationary response");
  if (!o.quiet && !r.frequency.held.empty()) std::cerr << "random: " << held_note(r, r.frequency, true) << "\n";
  r.stats = rr.statistics(r.frequency.sigma);
  if (!o.rms_band.empty()) r.band = rr.statistics(r.frequency.sigma, o.rms_band[0], o.rms_band[1]);
  for (int i = 0; i < o.psd_points; ++i)
    r.psd_w.push_back(o.psd_w_min * std::pow(o.psd_w_max / o.psd_w_min, double(i) / (o.psd_points - 1)));
  r.psd = rr.psd(r.frequency.sigma, r.psd_w);
  return r;
}

namespace {

// One-sided PSD unit of a quantity in `u`: u^2/(rad/s), "(ft/s^2)^2/(rad/s)".
std::string psd_unit(const std::string& u) {
  if (u.empty()) return "1/(rad/s)";
  const bool compound = u.find_first_of("/ *") != std::string::npos;
  return (compound ? "(" + u + ")" : u) + "^2/(rad/s)";
}

// The unit of an element's input z = c q + d q': that of the DOFs it combines (per second for
// velocities). An angle's coefficient is a lever arm, so an angle term has the others' unit;
// "" when those differ or a DOF has none.
std::string input_unit(const model::Model& m, const model::ElementTerm& e) {
  std::string u, angle;
  for (int j = 0; j < m.n(); ++j) {
    const auto i = static_cast<std::size_t>(j);
    if (e.c[i].is_zero() && e.d[i].is_zero()) continue;
    const std::string& dj = m.dof_unit(j);
    if (dj.empty()) return "";
    const std::string uj = e.c[i].is_zero() ? dj + "/s" : dj;
    if (dj == "rad") {
      angle = uj;
      continue;
    }
    if (!u.empty() && uj != u) return "";
    u = uj;
  }
  return u.empty() ? angle : u;
}

// The unit of an unknown standard deviation: its element input's, per second for a rate; the
// auxiliary moment's is the element's force unit, which the model does not carry ("").
std::string sigma_unit(const model::Model& m, const problems::Sigma& s) {
  if (s.of == problems::Sigma::Of::moment) return "";
  const std::string u = input_unit(m, m.elements[static_cast<std::size_t>(s.element)]);
  return s.of == problems::Sigma::Of::input ? u : u.empty() ? "1/s" : u + "/s";
}

class RandomFixedPoint : public core::Problem {
 public:
  // held: the unknowns held at their floor at the start (stuck friction), kept at start_x there.
  RandomFixedPoint(const model::Model& m, const RandomOptions& o, std::vector<problems::Sigma> u, std::vector<int> held,
                   Eigen::VectorXd start_x)
      : m_(m), o_(o), u_(std::move(u)), k_(static_cast<int>(u_.size())), held_(std::move(held)), x0_(std::move(start_x)) {}
  int dim() const override { return k_ + 1; }
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& F) const override {
    model::Model m = m_;  // the matrices depend on the parameter: rebuild at x(k)
    m.set_parameter_value(x(k_));
    problems::RandomResponse rr(m, o_.input, o_.hysteresis);
    rr.set_rel_tol(o_.rel_tol);
    const Eigen::VectorXd s = x.head(k_).array().exp().matrix();
    F = rr.frequency(s).array().log().matrix() - x.head(k_);
    for (int i : held_) F(i) = x(i) - x0_(i);
  }
  std::string invalid(const Eigen::VectorXd& x) const override {
    if (!(x(k_) > 0.0)) return m_.parameter() + " reached zero";
    model::Model m = m_;
    m.set_parameter_value(x(k_));
    const problems::RandomResponse rr(m, o_.input, o_.hysteresis);
    const Eigen::VectorXd s = x.head(k_).array().exp().matrix();
    if (!held_.empty()) {  // a held sigma stays held while the one it yields stays below it
      const Eigen::VectorXd computed = rr.frequency(s);
      for (int i : held_)
        if (computed(i) > s(i))
          return "the stuck element of " + u_[static_cast<std::size_t>(i)].label + " breaks away at " + m_.parameter() +
                 " = " + fmt(x(k_)) + " (the set of stuck elements changes; not continued past it)";
    }
    const auto at = rr.unstable_mode(s);
    return !at ? std::string()
               : "the statistically linearized system became unstable at " + m_.parameter() + " = " + fmt(x(k_)) +
                     " (eigenvalue " + eigenvalue_text(*at) + "): no stationary response past it";
  }
  // log sigmas are O(1) already; the parameter is measured relative to its case value.
  Eigen::VectorXd scale() const override {
    Eigen::VectorXd s = Eigen::VectorXd::Ones(k_ + 1);
    s(k_) = std::fabs(m_.parameter_value());
    return s;
  }
  core::Layout layout() const override {
    core::Layout l;
    for (const auto& u : u_) l.add("log_" + u.label, "");
    l.add(m_.parameter(), unit());
    return l;
  }
  std::vector<core::Column> columns() const override {
    std::vector<core::Column> c = {{m_.parameter(), unit()}};
    for (const auto& u : u_) c.push_back({u.label, sigma_unit(m_, u)});
    return c;
  }
  void record(const Eigen::VectorXd& x, std::vector<double>& row) const override {
    row = {x(k_)};
    for (int i = 0; i < k_; ++i) row.push_back(std::exp(x(i)));
  }

 private:
  std::string unit() const {
    return m_.parameters().has(m_.parameter()) ? m_.parameters().at(m_.parameter()).unit : std::string();
  }
  const model::Model& m_;
  const RandomOptions& o_;
  std::vector<problems::Sigma> u_;
  int k_;
  std::vector<int> held_;
  Eigen::VectorXd x0_;
};

}  // namespace

core::BranchRecord random_branch(const model::Model& m, const RandomOptions& o, double p_lo, double p_hi) {
  if (!(p_lo > 0.0 && p_hi > p_lo)) throw Error("random sweep: needs 0 < low < high, got " + fmt(p_lo) + ", " + fmt(p_hi));
  const RandomResult start = random_response(m, o);
  const int k = static_cast<int>(start.unknowns.size());
  Eigen::VectorXd x0(k + 1);
  x0.head(k) = start.frequency.sigma.array().log().matrix();
  x0(k) = m.parameter_value();
  RandomFixedPoint prob(m, o, start.unknowns, start.frequency.held, x0);
  // As for the point solve: integrals known to rel_tol bound the residual that can be reached.
  core::Options co = core::Options::steps(0.02, 0.1, std::max(1e-10, 10.0 * o.rel_tol), 400);
  co.monitors = {core::fold_monitor(k, m.parameter()), core::bound_monitor(k, p_lo, p_hi, m.parameter())};
  report_points(co, o.quiet, "random sweep: points",
                [&m, k](const Eigen::VectorXd& x) { return m.parameter() + " = " + fmt(x(k)); });
  core::BranchRecord r = core::make_record(prob, "random_sweep", m.name(), m.units(), "sweep", "sweep", co.tol);
  r.summary = "sweep";
  r.plot = {"Statistical linearization continued in " + m.parameter() + ": " + m.name(), m.parameter(),
            start.unknowns.front().label, {}, false, false, "", "standard deviation", {}};
  for (std::size_t i = 1; i < start.unknowns.size(); ++i) r.plot.extra_y.push_back(start.unknowns[i].label);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(k + 1);
  d(k) = 1.0;
  core::append_branch(r, prob, core::trace_both_ways(prob, x0, d, co, k), "statistical-linearization fixed point");
  return r;
}

namespace {
// "sigma(spring)" -> "sigma_spring": JSON keys usable as identifiers.
std::string identifier(const std::string& label) {
  std::string s;
  for (char c : label) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    if (ok) s += c;
    else if (!s.empty() && s.back() != '_') s += '_';
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  return s;
}
}  // namespace

namespace {
// rms of every DOF, its rate and acceleration, and every element input, as results named
// PREFIX<dof>[_dot|_ddot] and PREFIXinput_<element>.
void write_rms(core::BranchRecord& r, const model::Model& m, const problems::RandomResponse::Stats& st,
               const std::string& prefix, const std::string& note) {
  for (int i = 0; i < m.n(); ++i) {
    const std::string& u = m.dof_unit(i);
    const std::string name = prefix + m.dofs()[static_cast<std::size_t>(i)];
    r.set(name, st.rms_q(i), u, note);
    r.set(name + "_dot", st.rms_qdot(i), u.empty() ? "1/s" : u + "/s", note);
    const double a = st.rms_qddot(i);
    const std::string ua = u.empty() ? "1/s^2" : u + "/s^2";
    if (std::isfinite(a))
      r.set(name + "_ddot", a, ua, note);
    else
      r.set(name + "_ddot", std::nullopt, ua,
            "unbounded: the acceleration PSD falls no faster than 1/w (white noise, or an input through a damper)");
  }
  for (std::size_t e = 0; e < m.elements.size(); ++e)
    r.set(prefix + "input_" + m.elements[e].element->name(), st.rms_input(static_cast<int>(e)), input_unit(m, m.elements[e]),
          note);
}
}  // namespace

core::BranchRecord random_record(const model::Model& m, const RandomOptions& o, const RandomResult& res) {
  core::BranchRecord r;
  r.analysis = "random";
  r.model = m.name();
  r.units = m.units();
  r.table = "psd";
  r.plot_file = "psd";
  r.columns = {{"omega", "rad/s"}};
  for (int j = 0; j < m.n(); ++j) r.columns.push_back({"S_" + m.dofs()[j], psd_unit(m.dof_unit(j))});
  for (int j = 0; j < m.n(); ++j)
    r.columns.push_back({"S_" + m.dofs()[j] + "_ddot", psd_unit(m.dof_unit(j).empty() ? "1/s^2" : m.dof_unit(j) + "/s^2")});
  for (const auto& e : m.elements) r.columns.push_back({"S_input_" + e.element->name(), psd_unit(input_unit(m, e))});
  r.plot = {"Response PSD: " + m.name(), "omega", "S_" + m.dofs().front(), {}, true, true, "frequency",
            "one-sided PSD", {}};
  for (std::size_t j = 1; j < m.dofs().size(); ++j) r.plot.extra_y.push_back("S_" + m.dofs()[j]);
  for (std::size_t i = 0; i < res.psd_w.size(); ++i) {
    core::Row row;
    row.values = {res.psd_w[i]};
    for (int k = 0; k < res.psd.cols(); ++k) row.values.push_back(res.psd(static_cast<int>(i), k));
    r.rows.push_back(std::move(row));
  }
  core::BranchInfo grid;
  grid.description = "PSD grid";
  grid.rows = r.rows.size();
  r.branches.push_back(grid);
  r.set(m.parameter(), m.parameter_value(), m.parameters().has(m.parameter()) ? m.parameters().at(m.parameter()).unit : "");
  auto solution = [&](const std::string& tag, const problems::RandomResponse::Solution& s, bool run) {
    if (!run) {
      r.set(tag + "_converged", std::nullopt, "", s.why.empty() ? "not run" : s.why);
      return;
    }
    r.set(tag + "_converged", s.converged ? 1.0 : 0.0, "", s.why);
    r.set(tag + "_held", static_cast<double>(s.held.size()), "", held_note(res, s, tag == "frequency_domain"));
    r.set(tag + "_iterations", s.iterations);
    if (s.substitution_from >= 0)
      r.set(tag + "_substitution_from", s.substitution_from, "", "Newton stalled: substitution from this iteration on");
    r.set(tag + "_residual", s.residual);
    for (std::size_t i = 0; i < res.unknowns.size() && i < static_cast<std::size_t>(s.sigma.size()); ++i)
      r.set(tag + "_" + identifier(res.unknowns[i].label), s.sigma(static_cast<int>(i)), sigma_unit(m, res.unknowns[i]));
  };
  solution("frequency_domain", res.frequency, true);
  solution("lyapunov", res.lyapunov, res.lyapunov_run);
  write_rms(r, m, res.stats, "rms_", "");
  if (res.band)
    write_rms(r, m, *res.band, "band_rms_", "over " + fmt(o.rms_band[0]) + " to " + fmt(o.rms_band[1]) + " rad/s");
  r.set("input_units", std::nullopt, "", o.input_units);
  return r;
}

}  // namespace dfcont::analysis
