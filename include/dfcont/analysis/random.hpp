#pragma once
// Random response of a case: the statistical-linearization fixed point by both solvers, rms of
// every DOF, rate and element input, and PSDs. Track classes 4/5/6 use the seed's section 7.3
// values of K in S = K V / (w0^2 + w^2). No I/O here.
#include <string>
#include <vector>

#include "dfcont/core/branch_record.hpp"
#include "dfcont/io/case_file.hpp"
#include <optional>
#include <vector>

#include "dfcont/problems/random_response.hpp"

namespace dfcont::analysis {

struct RandomOptions {
  problems::RandomInput input;
  problems::Hysteresis hysteresis = problems::Hysteresis::narrowband;
  bool substitution = false;     // the seed's substitution instead of Newton
  double psd_w_min = 0.1, psd_w_max = 100.0;
  int psd_points = 400;
  double rel_tol = 1e-12;  // of the frequency-domain integrals
  std::vector<double> rms_band;  // rad/s: lo, hi; the rms over that band too (empty: none)
  std::string input_units = "input units";
  bool quiet = false;  // no progress on stderr (not a case key)
  // Monte Carlo (validate --analysis random): paths, seconds per path, noise knot spacing, seed.
  int mc_samples = 8;
  double mc_duration = 500.0, mc_step = 0.02;
  long mc_seed = 1;
  // [random] keys: input (white | track), Q, class (4 | 5 | 6) or K, w0, shape, hysteresis
  // (narrowband | auxiliary), solver (newton | substitution), psd_w_min, psd_w_max, psd_points, rel_tol,
  // rms_band, input_units, mc_samples, mc_duration, mc_step, mc_seed.
  static RandomOptions read(io::CaseConfig& cfg, const model::Model& m);
};

// The seed's section 7.3 alignment roughness K (rad ft) for track classes 4, 5, 6.
double track_class_K(int track_class);

struct RandomResult {
  std::vector<problems::Sigma> unknowns;
  problems::RandomResponse::Solution frequency, lyapunov;  // lyapunov.why set when not applicable
  bool lyapunov_run = false;
  problems::RandomResponse::Stats stats;
  std::optional<problems::RandomResponse::Stats> band;  // over RandomOptions::rms_band
  std::vector<double> psd_w;
  Eigen::MatrixXd psd;
};

RandomResult random_response(const model::Model& m, const RandomOptions& o);

// The point solution as a record for the writer: rows are the PSD grid (omega, S_<dof>,
// S_<dof>_ddot, S_input_<element>), results the sigmas of both solvers and every rms.
core::BranchRecord random_record(const model::Model& m, const RandomOptions& o, const RandomResult& r);

// The fixed point continued in the model parameter (speed; the track spectrum scales with it)
// by the continuation core: unknowns [log sigma..., p], equations log(computed) - log(assumed).
// Columns: the parameter, then one sigma per unknown.
core::BranchRecord random_branch(const model::Model& m, const RandomOptions& o, double p_lo, double p_hi);

}  // namespace dfcont::analysis
