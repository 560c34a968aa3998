#pragma once
// Forced-response branches: response amplitude versus forcing frequency (or input amplitude)
// by continuation, folds located and classified as jumps, slow-flow stability at every point,
// and the fold curve in (frequency, input amplitude) with its cusp. No I/O here.
#include <optional>
#include <string>
#include <vector>

#include "dfcont/core/branch_record.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/model/model.hpp"
#include "dfcont/problems/forced_response.hpp"
#include "dfcont/problems/harmonic_balance.hpp"

namespace dfcont::analysis {

struct ForcedOptions {
  problems::Sweep sweep = problems::Sweep::frequency;
  double w_min = 0.1, w_max = 10.0;   // rad/s, frequency range of a frequency sweep
  std::vector<double> amplitudes;     // input amplitudes A_R: one frequency branch each
  double frequency = 0.0;             // rad/s, fixed frequency of an amplitude sweep
  double AR_max = 0.0;                // largest input amplitude (amplitude sweep, fold curve)
  int output_dof = 0;                 // the DOF whose amplitude is reported and plotted
  std::vector<double> shape;          // weight of each input (default: all 1)
  core::Options steps = core::Options::steps(0.02, 0.1, 1e-12, 2000);  // h0, hmin, hmax, tol, max_points
  // Set: harmonic balance with a bias and H harmonics, Hill stability (else the first-harmonic DF
  // problem with the slow flow).
  std::optional<problems::HarmonicSetup> harmonics;
  // Inputs fixed to the track (rail joints every `speed_wavelength` length units): each row also
  // gets the vehicle speed w L / (2 pi speed_factor) in `speed_unit`, drawn on the x axis.
  double speed_wavelength = 0.0, speed_factor = 1.0;
  std::string speed_unit;
  bool quiet = false;
  static ForcedOptions read(io::CaseConfig& cfg, const model::Model& m);
};

// Forced-response branches as a branch record: columns omega, frequency_hz, input_amplitude,
// amplitude (output DOF), amp_/phase_deg_ per DOF; slow-flow spectrum per row; folds of a
// frequency sweep classified jump_up / jump_down (with jumps_to_amplitude) where a stable
// solution lies at the same frequency, plain folds otherwise. One branch per fixed value.
// With `harmonics`, the same from harmonic balance: columns gain bias_, h2_.. and peak_ per DOF.
// Results: peak_frequency, peak_amplitude, peak_input_amplitude; per branch hysteresis_from/to.
core::BranchRecord trace_forced(const model::Model& m, const ForcedOptions& o);

// Fold (jump) curve in (w, A_R) from the first fold of a frequency sweep, by the core's
// fold-augmented problem; its turning point in A_R is the cusp (results cusp_frequency,
// cusp_input_amplitude, cusp_amplitude).
core::BranchRecord fold_curve(const model::Model& m, const ForcedOptions& o);

struct ForcedCase {
  model::Model model;
  ForcedOptions options;
};
ForcedCase load_forced_case(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace dfcont::analysis
