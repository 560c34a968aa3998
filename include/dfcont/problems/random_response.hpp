#pragma once
// Random response by statistical linearization (seed sections 3.8, 7). A scalar Gaussian input
// xi(t) drives the model's inputs u_k = s_k xi(t - lag_k); every element is replaced by its
// Gaussian DF at the standard deviation of its own input (seed 3-84), or, for a series
// spring-slider, optionally by the seed's auxiliary moment state M' = K z' - a(sigma_M) M (3-86).
// Two solvers of the linearized system: the Lyapunov equation 0 = A P + P A^T + Q G G^T (3-80)
// with the track spectrum realised as a shaping filter (3-88), and frequency-domain integrals of
// |H(jw)|^2 S(w) with the input delays (7-1..7-7). Conventions: spectra are one-sided in w (rad/s),
// sigma^2 = int_0^inf S(w) dw; white noise of intensity Q (E[w(t) w(t + tau)] = Q delta(tau)) has
// S = Q / pi; the track spectrum S = K V / (w0^2 + w^2) (3-87) is white noise of intensity pi K V
// through xi' = -w0 xi + w (the seed prints +w0, an unstable filter).
#include <complex>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dfcont/model/model.hpp"

namespace dfcont::problems {

using model::cplx;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct RandomInput {
  enum class Kind { white, track, spatial } kind = Kind::white;
  double Q = 0.0;            // white: intensity
  double K = 0.0, w0 = 0.0;  // track: S = K V / (w0^2 + w^2), V = the model parameter
  // spatial: one-sided S(Omega) per (rad per model length); in time S(w) = S(w / V) / V.
  // Frequency-domain solver only (no finite shaping filter).
  std::function<double(double)> spatial;
  std::vector<double> spatial_cuts;  // wavenumbers (rad per model length) where S bends or jumps
  std::vector<double> shape; // weight of each model input (default 1)
  double spectrum(double w, double V) const;  // one-sided S(w) of xi
};

enum class Hysteresis { narrowband, auxiliary };

// One unknown standard deviation: of an element's input, of its rate, or of an auxiliary moment.
struct Sigma {
  int element;
  enum class Of { input, rate, moment } of;
  std::string label;
};

class RandomResponse {
 public:
  RandomResponse(const model::Model& m, RandomInput in, Hysteresis h = Hysteresis::narrowband);
  const std::vector<Sigma>& unknowns() const { return sig_; }
  // Relative tolerance of the frequency-domain integrals (default 1e-12).
  void set_rel_tol(double t) { rel_tol_ = t; }
  // Start with every friction element stuck (for a model whose friction-free linear form has no
  // stationary response) instead of from that linear form.
  void set_stuck_start(bool b) { stuck_start_ = b; }
  // Called after each residual evaluation of solve(): iteration (0 first) and residual (inf-norm).
  void set_on_iteration(std::function<void(int, double)> f) { on_iteration_ = std::move(f); }
  // The sigmas the linearized system produces when its DFs are taken at `s`.
  VectorXd lyapunov(const VectorXd& s) const;
  VectorXd frequency(const VectorXd& s) const;
  // Self-consistent sigmas: Newton on log sigma (finite-difference Jacobian, backtracking), or
  // the seed's substitution as a baseline.
  struct Solution {
    bool converged = false;
    VectorXd sigma;
    int iterations = 0;
    double residual = 0.0;  // max |log(computed / assumed)|
    std::string why;
    std::vector<int> held;  // unknowns held at their floor: a friction element that stays stuck
    int substitution_from = -1;  // Newton stalled: substitution from this iteration on
  };
  // The floor of a held sigma, as a fraction of its start value. The state-space covariance holds
  // higher: a stuck link's relative variance is a difference of absolute ones, lost to cancellation
  // below about 1e-8 of them.
  static constexpr double held_fraction(bool frequency_domain) { return frequency_domain ? 1e-8 : 1e-4; }
  Solution solve(bool use_frequency_domain, bool substitution = false, double tol = 1e-12, int max_iter = 100) const;

  // Statistics of the converged system (frequency domain): rms of each DOF, its rate and
  // acceleration (NaN where the acceleration PSD does not fall fast enough to integrate); rms of
  // each element input; and PSDs (one-sided) on a frequency grid.
  struct Stats {
    VectorXd rms_q, rms_qdot, rms_qddot, rms_input;
  };
  // Per DOF: whether its acceleration has a finite rms (its PSD falls faster than 1/w).
  std::vector<bool> acceleration_bounded(const VectorXd& s) const;
  // Over the band [w_lo, w_hi] (rad/s) when given: ride and comfort figures use one.
  Stats statistics(const VectorXd& s, double w_lo = 0.0, double w_hi = std::numeric_limits<double>::infinity()) const;
  // PSD of each DOF (columns) at the frequencies w.
  MatrixXd psd(const VectorXd& s, const std::vector<double>& w) const;
  bool delay_free() const;
  // An eigenvalue of the equivalent linear system at sigmas s in the right half plane, if any
  // (beyond rounding): such a fixed point is no stationary response, yet its frequency
  // integrals converge.
  std::optional<cplx> unstable_mode(const VectorXd& s) const;
  double parameter() const { return mats_.M.size() ? p_ : 0.0; }

 private:
  // Complex response of the DOFs and element inputs to a unit xi at frequency w.
  void transfer(const VectorXd& s, double w, model::VectorXcd& q, model::VectorXcd& z) const;
  // Generalised force of the inputs with phasors sh at w; zu: each element's input part.
  model::VectorXcd forcing(double w, const model::VectorXcd& sh, const std::vector<cplx>& N, std::vector<cplx>& zu) const;
  std::vector<cplx> gains(const VectorXd& s, double w) const;  // N_e(jw)
  double aux_rate(const VectorXd& s, int e) const;
  // Frequency-domain moments over [w_lo, w_hi] (rad/s).
  VectorXd integrate(const VectorXd& s, int what, double w_lo = 0.0,
                     double w_hi = std::numeric_limits<double>::infinity()) const;
  // First-order form in (q, q', the track filter's state when inputs and the input is track, the
  // auxiliary moments from aux0), with each element's input and rate rows in those states.
  struct StateSpace {
    MatrixXd A;
    VectorXd G;  // where the white noise enters
    std::vector<Eigen::RowVectorXd> z, zd;
    int aux0 = 0;
  };
  StateSpace state_space(const VectorXd& s, bool inputs) const;
  double scale_frequency() const;  // the highest peak frequency: the scale of the w = ws tan(th) map
  const model::Model& m_;
  RandomInput in_;
  Hysteresis hyst_;
  double rel_tol_ = 1e-12;
  bool stuck_start_ = false;
  std::function<void(int, double)> on_iteration_;
  double p_;
  model::Matrices mats_;
  std::vector<Sigma> sig_;
  std::vector<int> aux_;  // elements with an auxiliary moment state
  std::vector<double> cuts_;  // frequencies where the integrands peak
};

}  // namespace dfcont::problems
