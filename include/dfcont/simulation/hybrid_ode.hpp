#pragma once
// The exact nonlinear equations of a model as a first-order hybrid ODE, generated from the same
// definition as the DF system (never written a second time):
//   y = [q, q', s],  M q'' = Bu u + Bd u' - C q' - K q - sum_e b_e f_e(z_e, z_e', s_e),
//   z_e = c_e.q + d_e.q' + g_e.u + gd_e.u'.
// Non-smooth laws are integrated as modes with switching functions, not by smoothing:
// Coulomb parts stick (a constraint z_e' = 0 with its force solved for) while that force stays
// below F0 and slip otherwise; play operators (series spring-slider) are elastic or sliding;
// kinks of position laws (deadband contact/release, stops) are located as roots. A regularised
// mode (F0 tanh(z'/eps)) exists for comparison.
#include <array>

#include <Eigen/Dense>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dfcont/model/model.hpp"
#include "dfcont/simulation/random_signal.hpp"

namespace dfcont::simulation {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct OdeOptions {
  bool regularised = false;  // Coulomb parts as F0 tanh(z'/eps) instead of stick/slip modes
  double eps = 1e-4;         // regularisation width (input-rate units)
};

// u_k(t) = AR shape_k cos(w (t - lag_k)): the DF input A_R shape e^{-jw lag} as a time signal;
// or, with `signal`, u_k(t) = shape_k xi(t - lag_k) for a sampled random path xi.
struct Input {
  double w = 0.0, AR = 0.0;
  std::vector<double> shape;  // per model input (empty: all 1)
  std::shared_ptr<const SampledSignal> signal;
};

// What the integrator and the shooting method need of a hybrid ODE: the vector field of the
// current modes, switching functions, the mode update at an event, one continued parameter.
// HybridOde (a model's exact equations) is the one the tool uses; tests add textbook systems.
class HybridSystem {
 public:
  virtual ~HybridSystem() = default;
  virtual int size() const = 0;
  virtual int nroots() const { return 0; }
  virtual void rhs(double t, const double* y, double* dy) = 0;
  // df/dy of the current modes' field, when has_jacobian(); else the integrator differences rhs().
  virtual bool has_jacobian() const { return false; }
  virtual bool jacobian(double /*t*/, const double* /*y*/, Eigen::MatrixXd& /*J*/) { return false; }
  virtual void roots(double /*t*/, const double* /*y*/, double* /*g*/) {}
  // Chooses consistent modes at (t, y): at the start (found = nullptr) or after the roots flagged
  // in `found` (CVODE's root info). May move slider states onto their yield surface.
  virtual void update_modes(double /*t*/, double* /*y*/, const int* /*found*/) {}
  // Forgets the modes of an earlier run, so that update_modes(t, y, nullptr) derives them from
  // the state alone (every shot of a Newton iteration must see the same map).
  virtual void reset_modes() {}
  // States that stay exactly constant while their element is elastic (play-operator sliders).
  // An orbit on which one never moves is one of a family (every offset gives an orbit).
  virtual std::vector<int> slider_states() const { return {}; }
  // The parameter a periodic-orbit branch is continued in.
  virtual double continued() const = 0;
  virtual void set_continued(double p) = 0;
};

class HybridOde : public HybridSystem {
 public:
  HybridOde(const model::Model& m, const OdeOptions& o = {});
  const model::Model& model() const { return m_; }
  int size() const override { return 2 * n_ + ns_; }
  int n() const { return n_; }
  int nroots() const override { return static_cast<int>(kinks_.size() + frictions_.size() + 2 * plays_.size()); }

  void set_input(const Input& in);
  // Parameter p(t) = p0 + rate t (a speed ramp when rate != 0).
  void set_parameter(double p0, double rate = 0.0) { p0_ = p0, rate_ = rate; }
  double parameter(double t) const { return p0_ + rate_ * t; }

  void rhs(double t, const double* y, double* dy) override;
  // Linear parts exactly, element laws by scalar central differences, stuck parts projected.
  bool has_jacobian() const override { return true; }
  bool jacobian(double t, const double* y, Eigen::MatrixXd& J) override;
  void roots(double t, const double* y, double* g) override;
  void update_modes(double t, double* y, const int* found) override;
  void reset_modes() override;
  std::vector<int> slider_states() const override;

  // What set_continued moves: the model parameter (hunting), or the input's frequency or amplitude.
  enum class Continued { parameter, frequency, amplitude };
  void continue_in(Continued c) { continued_ = c; }
  double continued() const override;
  void set_continued(double p) override;
  const Input& input() const { return in_; }

  // Initial state from DOF positions and velocities (sliders centred).
  std::vector<double> initial_state(const VectorXd& q, const VectorXd& v) const;
  // The state at time t of the harmonic motion q = Re(X e^{jwt}) (a DF solution), with every
  // slider where a play operator driven by that motion sits in its steady cycle.
  std::vector<double> harmonic_state(const model::VectorXcd& X, double w, double t) const;
  // Element input z_e at a state (for energy and loop tests).
  double element_input(int e, double t, const double* y);
  double element_force(int e, double t, const double* y);
  int stuck_count() const;

 private:
  struct Friction {
    int e;
    double F0;
    int mode = 1;  // +-1: slipping with that sign, 0: stuck
    double lambda = 0.0;  // friction force while stuck
    bool can_stick = true;  // false when its input is a prescribed signal only
  };
  struct Play {
    int e, state;
    double width;
    int mode = 0;  // 0 elastic, +-1 sliding
  };
  struct Kink {
    int e;
    double at;
  };
  void evaluate(double t, const double* y);  // fills z_, zd_, R (all but stuck friction), inputs
  void solve_stuck();                        // lambda of stuck elements, accelerations
  // The stuck Coulomb parts' constraints C q'' = ..., their force directions B, M^-1 B and the
  // (rank-revealing) factors of C M^-1 B.
  struct StuckSet {
    std::vector<std::size_t> parts;
    MatrixXd B, C, MinvB;
    Eigen::CompleteOrthogonalDecomposition<MatrixXd> W;
  };
  // Rebuilt only when the stuck parts or the parameter changed (every right-hand side asks).
  const StuckSet& stuck_set();
  int friction_of(int e) const;

  const model::Model& m_;
  OdeOptions o_;
  int n_, ns_ = 0;
  double p0_ = 0.0, rate_ = 0.0;
  Input in_;
  Continued continued_ = Continued::parameter;
  std::vector<Friction> frictions_;
  std::vector<Play> plays_;
  std::vector<Kink> kinks_;
  std::vector<int> state_of_;  // element -> first state index (-1: none)
  // The matrices, M's factors and the stuck set at the last three parameter values: the
  // sensitivities' df/dp differences visit p - h, p + h and p at every step.
  struct AtParameter {
    double p = std::numeric_limits<double>::quiet_NaN();
    model::Matrices mats;
    Eigen::PartialPivLU<MatrixXd> lu;
    StuckSet stuck;
    bool stuck_valid = false;
  };
  std::array<AtParameter, 3> at_;
  int cur_ = 0, oldest_ = 0;
  const model::Matrices& mats() const { return at_[static_cast<std::size_t>(cur_)].mats; }
  const Eigen::PartialPivLU<MatrixXd>& lu() const { return at_[static_cast<std::size_t>(cur_)].lu; }
  // Scratch.
  VectorXd u_, ud_, udd_, z_, zd_, R_, acc_;
};

}  // namespace dfcont::simulation
