#pragma once
// A nonlinear element: its exact law (used by time integration) and its
// describing functions (used by the quasi-linear problems). Closed forms
// override the DF methods; every element also has the numeric path in
// numeric_df.hpp, against which the closed forms are tested.
//
// Conventions (df-reference.md section 1): for z = B + A sin(wt) the output is
// approximated by  mean + Re-part of gain:  N_p (z - B) + (N_q / w) zdot,
// gain = N_p + j N_q.  For Gaussian z ~ N(m, sigma^2), zdot ~ N(0, sigma_dot^2):
// f ~ mean + k (z - m) + c zdot.
#include <complex>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace dfcont::elements {

using cplx = std::complex<double>;

struct BiasSineDF {
  double mean = 0.0;  // mean output
  cplx gain;          // gain on the sinusoidal part
};

struct GaussianDF {
  double mean = 0.0;  // mean output E[f]
  double k = 0.0;     // gain on z - m
  double c = 0.0;     // gain on zdot
};

class Element {
 public:
  explicit Element(std::string name) : name_(std::move(name)) {}
  virtual ~Element() = default;
  Element(const Element&) = delete;
  Element& operator=(const Element&) = delete;

  virtual std::string kind() const = 0;
  const std::string& name() const { return name_; }
  std::string label() const { return "element '" + name_ + "' (" + kind() + ")"; }

  // ---- exact law
  virtual bool uses_position() const { return true; }
  virtual bool uses_rate() const { return false; }
  // Rate-independent hysteresis carried by internal states (play operator).
  virtual int state_size() const { return 0; }
  // Output for input z, rate zdot and internal state s (state_size() values).
  virtual double force(double z, double zdot, const double* s = nullptr) const = 0;
  // Moves the internal state to follow the input to z (exact for monotone input between calls).
  virtual void advance(double /*z*/, double* /*s*/) const {}
  // Rate of the internal state for an ODE integrator (between switching events).
  virtual void state_rate(double /*z*/, double /*zdot*/, const double* /*s*/, double* /*ds*/) const {}
  // Internal state of a cycle centred at z_center, before any slip.
  virtual void reset(double /*z_center*/, double* /*s*/) const {}
  // ---- what time integration needs to treat the law exactly (events instead of chattering)
  // F0 of a Coulomb part F0 sgn(zdot); force(z, 0) is then the rest of the law.
  virtual double coulomb_level() const { return 0.0; }
  // Half-width of a play operator (slider of a spring-slider): the state s yields when
  // |z - s| reaches it and then follows z.
  virtual double play_width() const { return 0.0; }
  // Values of z (and of zdot) where the law is not smooth: quadrature breakpoints.
  virtual std::vector<double> kinks() const { return {}; }
  virtual std::vector<double> rate_kinks() const { return {}; }
  // Amplitudes where the SIDF is not smooth (narrow-band quadrature breakpoints).
  virtual std::vector<double> amplitude_kinks() const;
  // Gain on z of the small-amplitude linear part (clearances open, sliders stuck,
  // Coulomb friction removed): the element's contribution to the linear model.
  virtual double linear_gain() const = 0;
  // Degree of the law when it is a polynomial in z (AFT is then free of aliasing for enough
  // samples); -1 when it is not (kinks, friction, tables).
  virtual int polynomial_degree() const { return -1; }
  // force(z, 0) is continuous and linear between kinks() (a Coulomb part aside): harmonic balance
  // then integrates the law exactly between the located crossings of the kinks.
  virtual bool piecewise_linear() const { return false; }
  // A contact that carries no load at input z (a lifted wheel): harmonic balance reports the
  // fraction of the period spent so.
  virtual bool lifted(double /*z*/) const { return false; }

  // ---- describing functions; defaults are the numeric path
  virtual bool closed_form() const { return false; }
  // Sinusoidal input z = A sin(wt).
  virtual cplx sidf(double A, double w) const;
  // d sidf / dA, for analytic Jacobians of the quasi-linear problems. Default: central
  // differences (one-sided next to an amplitude kink).
  virtual cplx sidf_dA(double A, double w) const;
  // d sidf / dw: zero unless the law uses the rate; then central differences.
  virtual cplx sidf_dw(double A, double w) const;
  // Bias plus sinusoid z = B + A sin(wt).
  virtual BiasSineDF didf(double B, double A, double w) const;
  // Gaussian input.
  virtual GaussianDF ridf(double m, double sigma, double sigma_dot) const;

  // Output samples over one settled cycle of a periodic sampled input.
  void steady_cycle(std::span<const double> z, std::span<const double> zdot, std::span<double> out) const;

 protected:
  // Argument checks shared by the DF entry points.
  void check_sine(double B, double A, double w) const;
  void check_gauss(double m, double sigma, double sigma_dot) const;

 private:
  std::string name_;
};

using ElementPtr = std::shared_ptr<const Element>;

}  // namespace dfcont::elements
