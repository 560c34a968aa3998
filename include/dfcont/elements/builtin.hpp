#pragma once
// The element library of seed sections 2 and 3, with closed-form DFs.
#include <string>

#include "dfcont/elements/element.hpp"

namespace dfcont::elements {

// Piecewise-linear odd spring: slope K1 inside |z| < delta, K2 outside.
// Covers hardening/softening (3-8), suspension stop (Fig. 2-5, K1 = Ks, K2 = Ks + Kst),
// creep saturation (2-10/2-11, K1 = f11, K2 = 0, delta = muN/f11) and, with K1 = 0,
// the deadband spring (3-6).
class PiecewiseLinear : public Element {
 public:
  PiecewiseLinear(std::string name, std::string kind, double K1, double K2, double delta);
  std::string kind() const override { return kind_; }
  double force(double z, double zdot, const double* s) const override;
  std::vector<double> kinks() const override;
  double linear_gain() const override { return delta_ > 0.0 ? K1_ : K2_; }
  int polynomial_degree() const override { return delta_ == 0.0 || K1_ == K2_ ? 1 : -1; }
  bool piecewise_linear() const override { return true; }
  bool closed_form() const override { return true; }
  cplx sidf(double A, double w) const override;
  cplx sidf_dA(double A, double w) const override;
  BiasSineDF didf(double B, double A, double w) const override;
  GaussianDF ridf(double m, double sigma, double sigma_dot) const override;

 private:
  std::string kind_;
  double K1_, K2_, delta_;
};

// Coulomb friction F0 sgn(zdot) (3-9) in parallel with a linear spring Ks (3-10); Ks = 0 is pure Coulomb.
class SpringCoulomb : public Element {
 public:
  SpringCoulomb(std::string name, std::string kind, double Ks, double F0);
  std::string kind() const override { return kind_; }
  bool uses_position() const override { return Ks_ != 0.0; }
  bool uses_rate() const override { return true; }
  double force(double z, double zdot, const double* s) const override;
  std::vector<double> rate_kinks() const override { return {0.0}; }
  double linear_gain() const override { return Ks_; }
  double coulomb_level() const override { return F0_; }
  bool piecewise_linear() const override { return true; }  // Ks z besides the Coulomb part
  bool closed_form() const override { return true; }
  cplx sidf(double A, double w) const override;
  cplx sidf_dA(double A, double w) const override;
  BiasSineDF didf(double B, double A, double w) const override;
  GaussianDF ridf(double m, double sigma, double sigma_dot) const override;

 private:
  std::string kind_;
  double Ks_, F0_;
};

// Series spring K + Coulomb slider with breakout K*psi0 (Jenkins element, 3-11, Fig. 2-6).
// State: slider position; M = K (z - s), |M| <= K psi0.
class Jenkins : public Element {
 public:
  Jenkins(std::string name, double K, double psi0, double Kbar);
  std::string kind() const override { return "jenkins"; }
  int state_size() const override { return 1; }
  double force(double z, double zdot, const double* s) const override;
  void advance(double z, double* s) const override;
  void state_rate(double z, double zdot, const double* s, double* ds) const override;
  void reset(double z_center, double* s) const override { s[0] = z_center; }
  std::vector<double> amplitude_kinks() const override { return {psi0_}; }
  double linear_gain() const override { return K_; }
  double play_width() const override { return psi0_; }
  bool closed_form() const override { return true; }
  cplx sidf(double A, double w) const override;
  cplx sidf_dA(double A, double w) const override;
  BiasSineDF didf(double B, double A, double w) const override;
  // Caughey narrow-band RIDF (df-reference.md section 6) at w_e = sigma_dot / sigma.
  GaussianDF ridf(double m, double sigma, double sigma_dot) const override;
  // Seed 3-37: coefficient a in  dM/dt + a M = K dpsi/dt  for the auxiliary moment state,
  // a = (Kbar/psi0) [1 - erf(K psi0 / (sqrt 2 sigma_M))]  (sgn^-1 as a deadband of slope Kbar).
  double seed_auxiliary_rate(double sigma_M) const;
  double K() const { return K_; }
  double psi0() const { return psi0_; }

 private:
  double K_, psi0_, Kbar_;
};

// beta z^3 (3-46).
class Cubic : public Element {
 public:
  Cubic(std::string name, double beta) : Element(std::move(name)), beta_(beta) {}
  std::string kind() const override { return "cubic"; }
  int polynomial_degree() const override { return 3; }
  double force(double z, double zdot, const double* s) const override;
  double linear_gain() const override { return 0.0; }
  bool closed_form() const override { return true; }
  cplx sidf(double A, double w) const override;
  cplx sidf_dA(double A, double w) const override;
  BiasSineDF didf(double B, double A, double w) const override;
  GaussianDF ridf(double m, double sigma, double sigma_dot) const override;

 private:
  double beta_;
};

// Compression-only spring with clearance and preload (Fig. 2-10): K max(z - e, 0),
// e = clearance - preload/K, z = compression measured from the reference position.
class OneSided : public Element {
 public:
  OneSided(std::string name, double K, double clearance, double preload);
  std::string kind() const override { return "one_sided"; }
  double force(double z, double zdot, const double* s) const override;
  std::vector<double> kinks() const override { return {e_}; }
  bool piecewise_linear() const override { return true; }
  double linear_gain() const override { return e_ < 0.0 ? K_ : 0.0; }
  bool closed_form() const override { return true; }
  cplx sidf(double A, double w) const override;
  cplx sidf_dA(double A, double w) const override;
  BiasSineDF didf(double B, double A, double w) const override;
  GaussianDF ridf(double m, double sigma, double sigma_dot) const override;
  double offset() const { return e_; }
  bool lifted(double z) const override { return z < e_; }

 private:
  double K_, e_;
};

// A spring group that pushes but never pulls, preloaded by a static load and measured from static
// equilibrium: K max(z, -d_st) = K max(z + d_st, 0) - K d_st (seed 2-19..2-24, the half-car of
// issue 12): the weight balances the preload, and the wheel lifts when z reaches -d_st.
class Contact : public OneSided {
 public:
  Contact(std::string name, double K, double d_st);
  std::string kind() const override { return "contact"; }
  double force(double z, double zdot, const double* s) const override;
  BiasSineDF didf(double B, double A, double w) const override;
  GaussianDF ridf(double m, double sigma, double sigma_dot) const override;

 private:
  double static_force_;
};

}  // namespace dfcont::elements
