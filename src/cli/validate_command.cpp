// dfcont validate CASE: the case's DF branch against simulation of the same model.
#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "dfcont/analysis/validation.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/svg_plot.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

namespace {

std::string validation_csv(const model::Model& m, const std::string& xname, const analysis::Validation& v) {
  io::Csv csv({xname, "df_amplitude", "exact_amplitude", "exact_half_p2p", "amplitude_error", "df_frequency",
               "exact_frequency", "frequency_error", "df_stable", "exact_stable", "max_multiplier", "grazing",
               "agrees", "comparable", "cpu_ms"},
              {"dfcont validate: model " + m.name() + "; units: " + m.units() + "; frequencies rad/s",
               "exact: the periodic orbit of the exact equations (shooting) at the same parameter on the same part of "
               "the branch; amplitudes are first harmonics; errors relative (exact/DF - 1), empty where not compared"});
  for (const auto& p : v.points)
    csv.row({p.p, p.df_amplitude, p.exact_amplitude, p.exact_p2p, p.amplitude_error, p.df_frequency, p.exact_frequency,
             p.frequency_error, p.df_marginal ? std::nan("") : p.df_stable ? 1.0 : 0.0, p.verdict == "not comparable" ? std::nan("") : p.exact_stable ? 1.0 : 0.0,
             p.max_multiplier, double(p.grazing), p.verdict == "agrees" ? 1.0 : 0.0,
             p.verdict == "not comparable" ? 0.0 : 1.0, p.cpu_ms});
  return csv.str();
}

std::string plot(const model::Model& m, const std::string& analysis, const analysis::Validation& v,
                 const std::vector<io::CurvePoint>& branch, const std::string& exact_y) {
  const bool hunt = analysis == "hunting";
  const std::string dof = exact_y.substr(3);  // "h1_y_w"
  const auto j = std::find(m.dofs().begin(), m.dofs().end(), dof) - m.dofs().begin();
  const std::string p_unit = m.parameters().has(m.parameter()) ? m.parameters().at(m.parameter()).unit : "";
  io::SvgPlot p("Validation: " + m.name() + " (DF against exact periodic orbits)",
                hunt ? io::axis_label(m.parameter(), p_unit) : "forcing frequency (rad/s)",
                io::axis_label("first-harmonic amplitude of " + dof, j < m.n() ? m.dof_unit(static_cast<int>(j)) : ""));
  io::add_stability_runs(p, branch, "DF stable", "DF unstable", "#7f7f7f", "#b0b0b0");
  std::vector<io::CurvePoint> ex;
  if (!v.exact.rows.empty()) {
    const int kx = 0, ky = v.exact.column(exact_y);
    for (const core::Row* row : v.exact.points())
      ex.push_back({row->branch, row->values[kx], row->values[static_cast<std::size_t>(ky)], row->spectrum.stable()});
  }
  io::add_stability_runs(p, ex, "exact stable", "exact unstable");
  io::Series pts;
  pts.label = "compared points (exact)";
  pts.markers = true;
  pts.color = io::palette(2);
  for (const auto& pt : v.points)
    if (pt.verdict != "not comparable") pts.x.push_back(pt.p), pts.y.push_back(pt.exact_amplitude);
  if (!pts.x.empty()) p.add(pts);
  auto curve = [&](const std::vector<std::pair<double, double>>& c, const std::string& label, std::size_t col) {
    io::Series s;
    s.label = label;
    s.color = io::palette(col);
    for (const auto& [x, y] : c) s.x.push_back(x), s.y.push_back(y);
    if (!s.x.empty()) p.add(s);
  };
  if (hunt && !v.ramps.empty()) curve(v.ramps.back().trace, "ramp-down (slowest rate, half p-p)", 3);
  curve(v.sweep_up, "simulated sweep up (half p-p)", 3);
  curve(v.sweep_down, "simulated sweep down (half p-p)", 4);
  return p.str();
}

std::string pct(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f %%", 100.0 * v);
  return b;
}
std::string g(double v, int digits = 6) {
  if (!std::isfinite(v)) return "-";
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}
std::string list_g(const std::vector<double>& v, int digits = 9) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + g(x, digits);
  return s.empty() ? "none" : s;
}

// A markdown section for validation/REPORT.md; every sentence is built from the numbers.
// The plot is linked as out/DIR/validation.svg, DIR the output directory's own name (run.sh writes
// validation/out/DIR: a case's second analysis has a directory of its own).
std::string report_md(const std::string& case_path, const std::string& out_dir, const model::Model& m,
                      const std::string& analysis, const analysis::Validation& v) {
  const bool hunt = analysis == "hunting";
  const std::string stem = case_stem(case_path);
  std::filesystem::path d = std::filesystem::path(out_dir).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();  // "out/x/"
  const std::string dir = d.filename().string();
  std::string s = "## " + stem + " (" + analysis + ", model " + m.name() + ")\n\n";
  s += "![" + stem + "](out/" + (dir.empty() ? stem : dir) + "/validation.svg)\n\n";
  s += "| " + std::string(hunt ? m.parameter() : "w (rad/s)") +
       " | DF amplitude | exact amplitude | error | DF w | exact w | error | DF | exact (Floquet) | max multiplier | verdict |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : v.points) {
    const bool cmp = p.verdict != "not comparable";
    s += "| " + g(p.p) + " | " + g(p.df_amplitude) + " | " + g(p.exact_amplitude) + " | " + pct(p.amplitude_error) +
         " | " + g(p.df_frequency) + " | " + g(p.exact_frequency) + " | " + pct(p.frequency_error) + " | " +
         analysis::df_stability(p) + " | " + (cmp ? (p.exact_stable ? "stable" : "unstable") : "-") + " | " +
         g(p.max_multiplier, 4) + " | " + p.verdict + (p.reason.empty() ? "" : " (" + p.reason + ")") + " |\n";
  }
  int stable_pts = 0, unstable_pts = 0, marginal_pts = 0;
  for (const auto& p : v.points)
    if (p.verdict != "not comparable") (p.df_marginal ? marginal_pts : p.df_stable ? stable_pts : unstable_pts)++;
  s += "\nCompared with an exact orbit: " + std::to_string(v.comparable) + " of " + std::to_string(v.points.size()) +
       " DF points (" + std::to_string(stable_pts) + " DF-stable, " + std::to_string(unstable_pts) +
       " DF-unstable" + (marginal_pts ? ", " + std::to_string(marginal_pts) + " DF-marginal, stability not compared" : "") +
       "); they agree (same stability where the DF is not marginal, errors within " + pct(analysis::kAgree) + ") at " +
       std::to_string(v.agreements) + ". Amplitude error: max " + pct(v.max_amplitude_error) + ", median " +
       pct(v.median_amplitude_error);
  if (hunt) s += "; frequency error: max " + pct(v.max_frequency_error) + ", median " + pct(v.median_frequency_error);
  s += ". Exact branch: " + std::to_string(v.exact.points().size()) + " orbits in " + g(v.exact_cpu_ms / 1000.0, 3) + " s";
  for (const auto& b : v.exact.branches)
    s += "; " + b.description + ": " + (b.start_stop_reason.empty() ? "" : b.start_stop_reason + " / ") + b.stop_reason;
  s += ".\n\n";
  std::vector<double> folds;
  for (const core::Row* f : v.exact.rows_of(core::SpecialKind::fold)) folds.push_back(f->values[0]);
  s += "Exact folds (" + std::string(hunt ? m.parameter() : "w") + "): " + list_g(folds) + ".\n\n";
  if (hunt && std::isfinite(v.exact_critical)) {
    s += "Nonlinear critical " + m.parameter() + ": DF " + g(v.df_critical, 9) + ", exact (lowest exact fold) " +
         g(v.exact_critical, 9) + " (DF " + pct(v.df_critical / v.exact_critical - 1.0) + " from it).\n\n";
    if (!v.ramps.empty()) {
      s += "Speed ramp-down of forward simulation (the industry procedure; hunting stops where the amplitude falls "
           "below the ramp_stop fraction):\n\n| rate | stop | off the exact fold |\n|---|---|---|\n";
      for (const auto& r : v.ramps) s += "| " + g(r.rate) + " | " + g(r.stop) + " | " + pct(r.stop / v.exact_critical - 1.0) + " |\n";
      s += "\nRate -> 0 (Aitken) estimate " + g(v.ramp_critical, 7) + ": bias " + pct(v.ramp_bias) +
           " against the exact fold.\n\n";
    }
  } else if (!hunt) {
    s += "Frequencies are not compared: the forcing sets the period of both. ";
    s += "Jumps: DF " + list_g(v.df_jumps) + "; forward-simulated sweep up " + list_g(v.jumps_up, 6) + ", sweep down " +
         list_g(v.jumps_down, 6) + " (to the sweep's frequency step)";
    const bool same = v.jumps_up.size() == 1 && v.jumps_down.size() == 1 && v.jumps_up[0] == v.jumps_down[0];
    s += same ? ": both directions jump at the same step (a steep change, no hysteresis seen at this resolution).\n\n" : ".\n\n";
  }
  if (std::isfinite(v.max_amplitude_error) && v.max_amplitude_error > analysis::kAgree) {
    const analysis::ValidationPoint* worst = nullptr;
    for (const auto& p : v.points)
      if (std::isfinite(p.amplitude_error) && (!worst || std::fabs(p.amplitude_error) > std::fabs(worst->amplitude_error)))
        worst = &p;
    s += "The largest DF amplitude error, " + pct(worst->amplitude_error) + ", is at " + g(worst->p) +
         (worst->df_marginal ? ", where the DF is marginal" : worst->df_stable ? " on the DF-stable part of the branch" : " on the DF-unstable part of the branch") +
         ".\n\n";
  }
  return s;
}

}  // namespace

namespace {

// The random case: statistical linearization against Monte Carlo.
int validate_random(const std::string& case_path, analysis::Case& c, const std::string& out_dir, const io::Json& prov) {
  const auto sl = analysis::random_response(c.model, *c.random);
  const auto& o = *c.random;
  if (o.input.kind == problems::RandomInput::Kind::spatial) {
    const std::string stem = case_stem(case_path);
    io::ensure_dir(out_dir);
    io::write_atomic(out_dir + "/report.md", "## " + stem + " (random)\n\nNo Monte Carlo: sample paths are generated "
                     "for white noise and the first-order track filter only; this case's spatial spectrum is "
                     "solved by the frequency-domain linearization alone (`dfcont random`).\n\n");
    std::cout << "wrote " << out_dir << "/report.md (no Monte Carlo for a spatial spectrum)\n";
    return 0;
  }
  const auto mc = analysis::monte_carlo(c.model, o, sl, c.sim, o.mc_samples, o.mc_duration, o.mc_step,
                                        static_cast<std::uint64_t>(o.mc_seed));
  io::Csv csv({"quantity", "linearized_rms", "monte_carlo_rms", "ci95", "error"},
              {"dfcont validate --analysis random: model " + c.model.name() + "; units: " + c.model.units(),
               "quantity index: DOFs then element inputs (see summary.json for names)"});
  const std::string stem = case_stem(case_path);
  std::string md = "## " + stem + " (random, model " + c.model.name() + ")\n\n| quantity | linearized rms | Monte Carlo rms | 95 % CI | error |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < mc.rows.size(); ++i) {
    const auto& r = mc.rows[i];
    const double err = r.linearized / r.simulated - 1.0;
    csv.row({double(i), r.linearized, r.simulated, r.ci95, err});
    md += "| " + r.label + " | " + g(r.linearized) + " | " + g(r.simulated) + " | +-" + g(r.ci95) +
          " | " + pct(err) + " |\n";
  }
  md += "\n" + std::to_string(mc.samples) + " sample paths of " + g(mc.duration) + " s (noise knots every " +
        g(mc.step) + " s, seeds from " + std::to_string(mc.seed) + "), CVODE on the exact equations; the "
        "linearized values are the frequency-domain fixed point. Where they differ by more than the interval, "
        "the Gaussian assumption of the linearization is what is off (the response of a hardening or "
        "stick-slip element is not Gaussian).\n\n";
  io::Json j = analysis::monte_carlo_summary(c.model, mc);
  j.set("provenance", prov);
  io::ensure_dir(out_dir);
  io::write_set({{out_dir + "/validation.csv", csv.str()}, {out_dir + "/summary.json", j.dump()}, {out_dir + "/report.md", md}});
  std::cout << "wrote " << out_dir << "/validation.csv, summary.json and report.md (" << mc.rows.size()
            << " quantities, " << mc.samples << " Monte Carlo paths)\n";
  return 0;
}

// The DF branch drawn behind the validated points.
std::vector<io::CurvePoint> curve(const core::BranchRecord& r, const std::string& x, const std::string& y) {
  std::vector<io::CurvePoint> out;
  const int kx = r.column(x), ky = r.column(y);
  for (const core::Row* row : r.points())
    out.push_back({row->branch, row->values[static_cast<std::size_t>(kx)], row->values[static_cast<std::size_t>(ky)],
                   row->spectrum.stable()});
  return out;
}

std::string join(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + g(x, 7);
  return s.empty() ? "-" : s;
}

// Fold errors of harmonic balance per H against the exact orbits, as a markdown table.
std::string harmonic_md(const analysis::Case& c, const std::string& which, const std::vector<analysis::HarmonicRow>& rows) {
  if (rows.empty()) return "";
  const bool forced = which == "forced";
  const double to_speed = forced && c.forced->speed_wavelength > 0
                              ? c.forced->speed_wavelength / (2.0 * std::numbers::pi * c.forced->speed_factor)
                              : 0.0;
  auto conv = [&](std::vector<double> v) {
    if (to_speed > 0) for (double& x : v) x *= to_speed;
    return v;
  };
  const std::string x = forced ? (to_speed > 0 ? "speed (" + c.forced->speed_unit + ")" : "frequency (rad/s)")
                               : c.model.parameter();
  std::string md = "\nHarmonic balance (bias + H harmonics, AFT with N samples; H = 0 is the DF) against the folds of the "
                   "exact orbits, " + x + ":\n\n| branch | H | N | folds | exact folds | fold errors | peak amplitude |" +
                   (forced ? " max lift fraction |" : "") + " CPU ms |\n|---|---|---|---|---|---|---|" + (forced ? "---|" : "") + "---|\n";
  for (const auto& r : rows) {
    std::string err;
    if (!forced && !r.folds.empty() && !r.exact.empty()) {
      // Hunting: the critical speed is the lowest fold of each (more folds may lie above it).
      err = pct(r.folds.front() / r.exact.front() - 1.0) + " (lowest)";
    } else {
      for (std::size_t i = 0; i < r.folds.size() && i < r.exact.size() && r.folds.size() == r.exact.size(); ++i)
        err += (err.empty() ? "" : ", ") + pct(r.folds[i] / r.exact[i] - 1.0);
      if (err.empty()) err = r.folds.size() == r.exact.size() ? "-" : "fold counts differ";
    }
    md += "| " + std::to_string(r.branch) + " | " + std::to_string(r.H) + " | " + (r.N ? std::to_string(r.N) : "-") + " | " +
          join(conv(r.folds)) + (r.note.empty() ? "" : " (" + r.note + ")") + " | " + join(conv(r.exact)) + " | " + err + " | " +
          g(r.peak) + " |" + (forced ? " " + g(r.lift, 3) + " |" : "") + " " + g(r.cpu_ms, 4) + " |\n";
  }
  return md + "\n";
}

}  // namespace

int run_validate(const std::vector<std::string>& args) {
  po::options_description opts("dfcont validate CASE [options]");
  std::string which;
  int points = 10;
  opts.add_options()("analysis", po::value(&which), "hunting | forced | random (default: the case's section)")(
      "points", po::value(&points)->default_value(10), "DF points compared with exact orbits, spread along the branch");
  const auto a = parse_case_args("validate", args, opts,
                                 "Writes DIR/validation.csv, DIR/summary.json, DIR/validation.svg and DIR/report.md.\n"
                                 "Example: dfcont validate cases/wheelset_deadband.ini --points 8\n");
  if (!a) return 0;
  const std::string& case_path = a->case_path;
  const std::string& out_dir = a->out_dir;
  if (points < 1 || points > 1000) throw Error("--points = " + std::to_string(points) + " must be in [1, 1000]");
  analysis::Case c = analysis::load_case(case_path, a->sets);
  if (which.empty()) which = c.hunting ? "hunting" : c.forced ? "forced" : "random";
  if (which != "hunting" && which != "forced" && which != "random")
    throw Error("--analysis '" + which + "' must be hunting, forced or random");
  analysis::require_section(c, case_path, which);
  const auto claim = claim_output(*a);
  const bool quiet = a->quiet;
  c.sim.quiet = quiet;
  if (c.random) c.random->quiet = quiet;
  if (which == "random") return validate_random(case_path, c, out_dir, provenance(*a, c.model));
  // Point by point the DF is compared (its rows start the exact orbits); harmonic balance is
  // compared fold by fold below, for the orders in [simulate] harmonics.
  if (c.hunting) c.hunting->harmonics.reset();
  if (c.forced) c.forced->harmonics.reset();
  analysis::Validation v;
  std::vector<io::CurvePoint> branch;
  std::string exact_y;
  if (which == "hunting") {
    c.hunting->quiet = quiet;
    const auto df = analysis::trace_hunting(c.model, *c.hunting);
    branch = curve(df, c.model.parameter(), "amplitude");
    v = analysis::validate_hunting(c.model, *c.hunting, df, c.sim, points);
    exact_y = "h1_" + c.model.dofs()[static_cast<std::size_t>(c.hunting->ref_dof)];
  } else {
    c.forced->quiet = quiet;
    const auto df = analysis::trace_forced(c.model, *c.forced);
    branch = curve(df, "omega", "amplitude");
    v = analysis::validate_forced(c.model, *c.forced, df, c.sim, points);
    exact_y = "h1_" + c.model.dofs()[static_cast<std::size_t>(c.forced->output_dof)];
  }
  const std::vector<analysis::HarmonicRow> hb =
      which == "hunting" ? analysis::harmonic_hunting(c.model, *c.hunting, v, c.sim.harmonics)
                         : analysis::harmonic_forced(c.model, *c.forced, v, c.sim.harmonics);
  io::Json js = analysis::validation_summary(c.model, which, v);
  js.set("provenance", provenance(*a, c.model));
  io::ensure_dir(out_dir);
  io::write_set({{out_dir + "/validation.csv", validation_csv(c.model, which == "hunting" ? c.model.parameter() : "frequency", v)},
                 {out_dir + "/summary.json", js.dump()},
                 {out_dir + "/validation.svg", plot(c.model, which, v, branch, exact_y)},
                 {out_dir + "/report.md", report_md(case_path, out_dir, c.model, which, v) + harmonic_md(c, which, hb)}});
  std::cout << "wrote " << out_dir << "/validation.csv, summary.json, validation.svg and report.md (" << v.points.size()
            << " points, " << v.comparable << " compared with exact orbits, " << v.agreements << " agree)\n";
  return 0;
}

}  // namespace dfcont::cli
