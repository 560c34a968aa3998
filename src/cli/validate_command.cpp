// dfcont validate CASE: the case's DF branch against simulation of the same model.
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>

#include "dfcont/analysis/validation.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/svg_plot.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

namespace {

io::Json num_or_null(double v) { return std::isfinite(v) ? io::Json(v) : io::Json(); }

io::Json list(const std::vector<double>& v) {
  io::Json a = io::Json::array();
  for (double x : v) a.push(x);
  return a;
}

void write_csv(const std::string& path, const model::Model& m, const std::string& xname,
               const analysis::Validation& v) {
  io::Csv csv({xname, "df_amplitude", "sim_amplitude", "amplitude_error", "df_frequency", "sim_frequency",
               "frequency_error", "df_stable", "sim_stable", "agree", "floquet_max", "events", "cpu_ms"},
              {"dfcont validate: model " + m.name() + "; units: " + m.units() + "; frequencies rad/s",
               "errors relative (sim/DF - 1), empty where the simulation left the DF cycle"});
  for (const auto& p : v.points)
    csv.row({p.p, p.df_amplitude, p.sim_amplitude, p.amplitude_error, p.df_frequency, p.sim_frequency,
             p.frequency_error, p.df_verdict == "stable" ? 1.0 : 0.0, p.sim_verdict == "stable" ? 1.0 : 0.0,
             p.agree ? 1.0 : 0.0, p.floquet_max, double(p.events), p.cpu_ms});
  io::write_atomic(path, csv.str());
}

io::Json summary(const model::Model& m, const std::string& analysis, const analysis::Validation& v) {
  io::Json j = io::Json::object();
  j.set("model", m.name()).set("analysis", analysis).set("units", m.units()).set("frequency_units", "rad/s");
  io::Json pts = io::Json::array();
  for (const auto& p : v.points)
    pts.push(io::Json::object()
                 .set(analysis == "hunting" ? m.parameter() : "frequency", p.p)
                 .set("df_amplitude", p.df_amplitude)
                 .set("sim_amplitude", p.sim_amplitude)
                 .set("amplitude_error", num_or_null(p.amplitude_error))
                 .set("df_frequency", p.df_frequency)
                 .set("sim_frequency", p.sim_frequency)
                 .set("frequency_error", num_or_null(p.frequency_error))
                 .set("df_stability", p.df_verdict)
                 .set("sim_stability", p.sim_verdict)
                 .set("sim_outcome", p.outcome)
                 .set("floquet_max_multiplier", num_or_null(p.floquet_max))
                 .set("agree", p.agree));
  j.set("points", pts);
  j.set("max_amplitude_error", num_or_null(v.max_amplitude_error))
      .set("median_amplitude_error", num_or_null(v.median_amplitude_error))
      .set("max_frequency_error", num_or_null(v.max_frequency_error))
      .set("median_frequency_error", num_or_null(v.median_frequency_error))
      .set("stability_agreements", v.agreements)
      .set("points_validated", v.points.size());
  if (analysis == "hunting") {
    j.set("df_nonlinear_critical_speed", num_or_null(v.df_critical));
    io::Json ramps = io::Json::array();
    for (const auto& r : v.ramps) ramps.push(io::Json::object().set("rate", r.rate).set("stop_speed", num_or_null(r.stop)));
    j.set("ramps", ramps);
    j.set("sim_nonlinear_critical_speed", num_or_null(v.sim_critical));
    j.set("sim_nonlinear_critical_speed_note",
          "rate -> 0 limit (Aitken) of the speeds where hunting stopped in ramps of halving rate");
  } else {
    j.set("df_jump_frequencies", list(v.df_jumps)).set("sim_jump_frequencies", list(v.sim_jumps));
  }
  return j;
}

std::string plot(const model::Model& m, const std::string& analysis, const analysis::Validation& v,
                 const std::vector<io::CurvePoint>& branch) {
  const bool hunt = analysis == "hunting";
  io::SvgPlot p("Validation: " + m.name(), hunt ? m.parameter() + " (" + m.units() + ")" : "frequency (rad/s)",
                "amplitude");
  io::add_stability_runs(p, branch, "DF stable", "DF unstable");
  io::Series sim;
  sim.label = "simulated steady state";
  sim.markers = true;
  sim.color = io::palette(2);
  for (const auto& pt : v.points)
    if (std::isfinite(pt.amplitude_error)) sim.x.push_back(pt.p), sim.y.push_back(pt.sim_amplitude);
  p.add(sim);
  auto curve = [&](const std::vector<std::pair<double, double>>& c, const std::string& label, std::size_t col) {
    io::Series s;
    s.label = label;
    s.color = io::palette(col);
    for (const auto& [x, y] : c) s.x.push_back(x), s.y.push_back(y);
    if (!s.x.empty()) p.add(s);
  };
  if (hunt && !v.ramps.empty()) curve(v.ramps.back().trace, "ramp-down (slowest rate)", 3);
  curve(v.sweep_up, "simulated sweep up", 3);
  curve(v.sweep_down, "simulated sweep down", 4);
  return p.str();
}

std::string pct(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f %%", 100.0 * v);
  return b;
}
std::string g(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// A markdown section for validation/REPORT.md, its notes derived from the numbers.
std::string report_md(const std::string& case_path, const model::Model& m, const std::string& analysis,
                      const analysis::Validation& v) {
  const bool hunt = analysis == "hunting";
  const std::string stem = default_out_dir(case_path).substr(4);
  std::string s = "## " + stem + " (" + analysis + ", model " + m.name() + ")\n\n";
  s += "![" + stem + "](out/" + stem + "/validation.svg)\n\n";
  s += "| " + std::string(hunt ? m.parameter() : "w (rad/s)") +
       " | DF amplitude | simulated | error | DF w | simulated w | error | DF | simulation | Floquet max |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : v.points)
    s += "| " + g(p.p) + " | " + g(p.df_amplitude) + " | " + g(p.sim_amplitude) + " | " + pct(p.amplitude_error) +
         " | " + g(p.df_frequency) + " | " + g(p.sim_frequency) + " | " + pct(p.frequency_error) + " | " +
         p.df_verdict + " | " + p.sim_verdict + " (" + p.outcome + ") | " + g(p.floquet_max) + " |\n";
  s += "\nAmplitude error: max " + pct(v.max_amplitude_error) + ", median " + pct(v.median_amplitude_error);
  if (hunt) s += "; frequency error: max " + pct(v.max_frequency_error) + ", median " + pct(v.median_frequency_error);
  s += ". Stability verdicts agree at " + std::to_string(v.agreements) + " of " + std::to_string(v.points.size()) +
       " points.\n\n";
  if (hunt && !v.ramps.empty()) {
    s += "Speed ramp-down (hunting stops where the amplitude falls below the ramp_stop fraction):\n\n| rate | stop |\n|---|---|\n";
    for (const auto& r : v.ramps) s += "| " + g(r.rate) + " | " + g(r.stop) + " |\n";
    s += "\nDF nonlinear critical " + m.parameter() + ": " + g(v.df_critical) + "; simulated (rate -> 0): " +
         g(v.sim_critical) + " (" + pct(v.sim_critical / v.df_critical - 1.0) + ").\n\n";
  }
  if (!hunt) {
    std::string dj, sj;
    for (double x : v.df_jumps) dj += (dj.empty() ? "" : ", ") + g(x);
    for (double x : v.sim_jumps) sj += (sj.empty() ? "" : ", ") + g(x);
    s += "Jump frequencies: DF " + (dj.empty() ? std::string("none") : dj) + "; simulated sweeps up and down " +
         (sj.empty() ? std::string("none") : sj) + " (to the sweep's frequency step).\n\n";
  }
  // Honest notes: where the single-harmonic DF is off, say so and why.
  if (std::isfinite(v.max_amplitude_error) && v.max_amplitude_error > 0.05) {
    const analysis::ValidationPoint* worst = nullptr;
    for (const auto& p : v.points)
      if (std::isfinite(p.amplitude_error) && (!worst || std::fabs(p.amplitude_error) > std::fabs(worst->amplitude_error)))
        worst = &p;
    s += "Note: the DF amplitude is off by up to " + pct(v.max_amplitude_error) + " (at " + g(worst->p) +
         "): there the motion is far from a single sinusoid, which the DF assumes (insufficient filtering "
         "of the harmonics by the linear part, seed section 3.1).\n\n";
  }
  if (std::isfinite(v.max_frequency_error) && v.max_frequency_error > 0.05)
    s += "Note: the DF frequency is off by up to " + pct(v.max_frequency_error) +
         ": the higher harmonics that the DF neglects shift the period of a strongly nonlinear cycle.\n\n";
  if (hunt && std::isfinite(v.sim_critical) && std::fabs(v.sim_critical / v.df_critical - 1.0) > 0.05)
    s += "Note: in simulation hunting persists down to " + g(v.sim_critical) + ", " +
         pct(1.0 - v.sim_critical / v.df_critical) + " below the DF fold. Near the fold the cycle is at flange "
         "contact with a sliding friction element, a motion with strong harmonics that a single-harmonic DF "
         "misses; the stable branch above the fold agrees (table).\n\n";
  if (v.agreements < static_cast<int>(v.points.size()))
    s += "Note: the verdicts differ at " + std::to_string(v.points.size() - static_cast<std::size_t>(v.agreements)) +
         " point(s); near a fold both verdicts are marginal, and a grazing contact makes the Poincare map "
         "non-smooth, so finite-difference multipliers there are uncertain.\n\n";
  return s;
}

}  // namespace

namespace {

// The random case: statistical linearization against Monte Carlo.
int validate_random(const std::string& case_path, analysis::Case& c, const std::string& out_dir) {
  const auto sl = analysis::random_response(c.model, *c.random);
  const auto& o = *c.random;
  if (o.input.kind == problems::RandomInput::Kind::spatial) {
    const std::string stem = default_out_dir(case_path).substr(4);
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
  io::Json rows = io::Json::array();
  const std::string stem = default_out_dir(case_path).substr(4);
  std::string md = "## " + stem + " (random, model " + c.model.name() + ")\n\n| quantity | linearized rms | Monte Carlo rms | 95 % CI | error |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < mc.rows.size(); ++i) {
    const auto& r = mc.rows[i];
    const double err = r.linearized / r.simulated - 1.0;
    csv.row({double(i), r.linearized, r.simulated, r.ci95, err});
    rows.push(io::Json::object().set("quantity", r.label).set("linearized_rms", r.linearized).set(
        "monte_carlo_rms", r.simulated).set("ci95", r.ci95).set("relative_error", err));
    md += "| " + r.label + " | " + g(r.linearized) + " | " + g(r.simulated) + " | +-" + g(r.ci95) +
          " | " + pct(err) + " |\n";
  }
  md += "\n" + std::to_string(mc.samples) + " sample paths of " + g(mc.duration) + " s (noise knots every " +
        g(mc.step) + " s, seeds from " + std::to_string(mc.seed) + "), CVODE on the exact equations; the "
        "linearized values are the frequency-domain fixed point. Where they differ by more than the interval, "
        "the Gaussian assumption of the linearization is what is off (the response of a hardening or "
        "stick-slip element is not Gaussian).\n\n";
  io::Json j = io::Json::object();
  j.set("model", c.model.name()).set("analysis", "random").set("units", c.model.units());
  j.set("samples", mc.samples).set("duration", mc.duration).set("step", mc.step).set("seed", double(mc.seed));
  j.set("rows", rows);
  io::ensure_dir(out_dir);
  io::write_atomic(out_dir + "/validation.csv", csv.str());
  io::write_atomic(out_dir + "/summary.json", j.dump());
  io::write_atomic(out_dir + "/report.md", md);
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

}  // namespace

int run_validate(const std::vector<std::string>& args) {
  po::options_description opts("dfcont validate CASE [options]");
  std::string which;
  int points = 10;
  opts.add_options()("analysis", po::value(&which), "hunting | forced | random (default: the case's section)")(
      "points", po::value(&points)->default_value(10), "DF points to simulate, spread along the branch");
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
  const bool quiet = a->quiet;
  c.sim.quiet = quiet;
  if (which == "random") return validate_random(case_path, c, out_dir);
  analysis::Validation v;
  std::vector<io::CurvePoint> branch;
  if (which == "hunting") {
    c.hunting->quiet = quiet;
    const auto df = analysis::trace_hunting(c.model, *c.hunting);
    branch = curve(df, c.model.parameter(), "amplitude");
    v = analysis::validate_hunting(c.model, *c.hunting, df, c.sim, points);
  } else {
    c.forced->quiet = quiet;
    const auto df = analysis::trace_forced(c.model, *c.forced);
    branch = curve(df, "omega", "amplitude");
    v = analysis::validate_forced(c.model, *c.forced, df, c.sim, points);
  }
  io::ensure_dir(out_dir);
  write_csv(out_dir + "/validation.csv", c.model, which == "hunting" ? c.model.parameter() : "frequency", v);
  io::write_atomic(out_dir + "/summary.json", summary(c.model, which, v).dump());
  io::write_atomic(out_dir + "/validation.svg", plot(c.model, which, v, branch));
  io::write_atomic(out_dir + "/report.md", report_md(case_path, c.model, which, v));
  std::cout << "wrote " << out_dir << "/validation.csv, summary.json and validation.svg (" << v.points.size()
            << " points, stability agrees at " << v.agreements << ")\n";
  return 0;
}

}  // namespace dfcont::cli
