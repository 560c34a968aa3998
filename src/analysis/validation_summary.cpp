#include <cmath>

#include "dfcont/analysis/validation.hpp"

namespace dfcont::analysis {

namespace {
io::Json num_or_null(double v) { return std::isfinite(v) ? io::Json(v) : io::Json(); }

io::Json list(const std::vector<double>& v) {
  io::Json a = io::Json::array();
  for (double x : v) a.push(x);
  return a;
}

}  // namespace

io::Json validation_summary(const model::Model& m, const std::string& analysis, const Validation& v) {
  io::Json j = io::Json::object();
  j.set("schema", "validation").set("model", m.name()).set("analysis", analysis).set("units", m.units()).set(
      "frequency_units", "rad/s");
  j.set("reference", "exact periodic orbits of the same model's hybrid ODE by shooting (Floquet stability)");
  io::Json pts = io::Json::array();
  for (const auto& p : v.points)
    pts.push(io::Json::object()
                 .set(analysis == "hunting" ? m.parameter() : "frequency", p.p)
                 .set("df_amplitude", p.df_amplitude)
                 .set("exact_amplitude", num_or_null(p.exact_amplitude))
                 .set("exact_half_peak_to_peak", num_or_null(p.exact_p2p))
                 .set("amplitude_error", num_or_null(p.amplitude_error))
                 .set("df_frequency", p.df_frequency)
                 .set("exact_frequency", num_or_null(p.exact_frequency))
                 .set("frequency_error", num_or_null(p.frequency_error))
                 .set("df_stability", df_stability(p))
                 .set("exact_stability", p.verdict == "not comparable" ? "" : p.exact_stable ? "stable" : "unstable")
                 .set("max_multiplier", num_or_null(p.max_multiplier))
                 .set("grazing_events", p.grazing)
                 .set("verdict", p.verdict)
                 .set("reason", p.reason));
  j.set("points", pts);
  j.set("max_amplitude_error", num_or_null(v.max_amplitude_error))
      .set("median_amplitude_error", num_or_null(v.median_amplitude_error))
      .set("max_frequency_error", num_or_null(v.max_frequency_error))
      .set("median_frequency_error", num_or_null(v.median_frequency_error))
      .set("agreements", v.agreements)
      .set("comparable", v.comparable)
      .set("points_validated", v.points.size())
      .set("agreement_tolerance", kAgree)
      .set("exact_branch_cpu_s", v.exact_cpu_ms / 1000.0);
  io::Json folds = io::Json::array();
  for (const core::Row* f : v.exact.rows_of(core::SpecialKind::fold)) folds.push(f->values[0]);
  j.set("exact_folds", folds);
  if (analysis == "hunting") {
    j.set("df_nonlinear_critical_speed", num_or_null(v.df_critical));
    j.set("exact_nonlinear_critical_speed", num_or_null(v.exact_critical));
    j.set("sim_nonlinear_critical_speed", num_or_null(v.exact_critical));
    j.set("sim_nonlinear_critical_speed_note", "the lowest fold of the exact periodic-orbit branch (shooting)");
    io::Json ramps = io::Json::array();
    for (const auto& r : v.ramps) ramps.push(io::Json::object().set("rate", r.rate).set("stop_speed", num_or_null(r.stop)));
    j.set("ramps", ramps);
    j.set("ramp_down_critical_speed", num_or_null(v.ramp_critical)).set("ramp_down_bias", num_or_null(v.ramp_bias));
    j.set("ramp_down_note", "rate -> 0 limit (Aitken) of the speeds where hunting stopped in ramps of halving rate; "
                            "bias relative to the exact fold");
  } else {
    j.set("df_jump_frequencies", list(v.df_jumps))
        .set("exact_fold_frequencies", list(v.exact_folds))
        .set("sweep_up_jump_frequencies", list(v.jumps_up))
        .set("sweep_down_jump_frequencies", list(v.jumps_down));
  }
  return j;
}

io::Json monte_carlo_summary(const model::Model& m, const MonteCarlo& mc) {
  io::Json rows = io::Json::array();
  for (const auto& r : mc.rows)
    rows.push(io::Json::object().set("quantity", r.label).set("linearized_rms", r.linearized).set(
        "monte_carlo_rms", r.simulated).set("ci95", r.ci95).set("relative_error", r.linearized / r.simulated - 1.0));
  io::Json j = io::Json::object();
  j.set("schema", "monte_carlo").set("model", m.name()).set("analysis", "random").set("units", m.units());
  j.set("samples", mc.samples).set("duration", mc.duration).set("step", mc.step).set("seed", double(mc.seed));
  j.set("rows", rows);
  return j;
}

}  // namespace dfcont::analysis
