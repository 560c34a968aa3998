#pragma once
// Forced-response branches: response amplitude versus forcing frequency (or input amplitude)
// by continuation, folds located and classified as jumps, slow-flow stability at every point,
// and the fold curve in (frequency, input amplitude) with its cusp. No I/O here.
#include <string>
#include <vector>

#include "dfcont/io/case_file.hpp"
#include "dfcont/model/model.hpp"
#include "dfcont/problems/forced_response.hpp"

namespace dfcont::analysis {

struct ForcedOptions {
  problems::Sweep sweep = problems::Sweep::frequency;
  double w_min = 0.1, w_max = 10.0;   // rad/s, frequency range of a frequency sweep
  std::vector<double> amplitudes;     // input amplitudes A_R: one frequency branch each
  double frequency = 0.0;             // rad/s, fixed frequency of an amplitude sweep
  double AR_max = 0.0;                // largest input amplitude (amplitude sweep, fold curve)
  int output_dof = 0;                 // the DOF whose amplitude is reported and plotted
  std::vector<double> shape;          // weight of each input (default: all 1)
  int max_points = 2000;
  double h0 = 0.02, hmax = 0.1, tol = 1e-12;
  bool quiet = false;
  static ForcedOptions read(io::CaseConfig& cfg, const model::Model& m);
};

struct ForcedPoint {
  int branch = 0;
  double w = 0.0, AR = 0.0, amplitude = 0.0, residual = 0.0;
  model::VectorXcd X;
  problems::ForcedStability stability;
};

struct Jump {
  double w = 0.0, AR = 0.0, amplitude = 0.0;
  std::string kind;  // "jump_up" | "jump_down" (frequency sweep), "fold" otherwise
  model::VectorXcd X;
  double to = 0.0;   // amplitude the response jumps to (jumps only)
};

struct ForcedBranch {
  double AR_or_w = 0.0;  // the fixed value
  int points = 0;
  std::string stop_reason;
};

struct ForcedResult {
  std::vector<ForcedPoint> points;
  std::vector<Jump> folds;
  std::vector<ForcedBranch> branches;
  ForcedPoint peak;  // largest response amplitude over all points
};

ForcedResult trace_forced(const model::Model& m, const ForcedOptions& o);

// Fold curve in (w, A_R) from the folds of a frequency sweep; the cusp is its lowest A_R.
struct FoldCurvePoint {
  double w = 0.0, AR = 0.0, amplitude = 0.0;
};
struct FoldCurveResult {
  std::vector<FoldCurvePoint> points;
  bool cusp_found = false;
  FoldCurvePoint cusp;
  std::vector<std::string> stop_reasons;
};
FoldCurveResult fold_curve(const model::Model& m, const ForcedOptions& o);

struct ForcedCase {
  model::Model model;
  ForcedOptions options;
};
ForcedCase load_forced_case(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace dfcont::analysis
