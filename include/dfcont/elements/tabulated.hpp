#pragma once
// A law f(z) given as a table: strictly increasing grid, linear or monotone
// cubic (Fritsch-Carlson PCHIP) interpolation, and a declared extrapolation.
// With linear interpolation its SIDF is closed form (exact for the piecewise-linear law);
// the other DFs, and PCHIP tables, come from the numeric path split at the knots.
#include <memory>
#include <string>
#include <vector>

#include "dfcont/elements/element.hpp"

namespace dfcont::elements {

enum class Interp { linear, pchip };
enum class Extrap { linear, constant, error };

Interp parse_interp(const std::string& owner, const std::string& s);
Extrap parse_extrap(const std::string& owner, const std::string& s);

class Tabulated : public Element {
 public:
  // `source` names where the data came from, for messages.
  Tabulated(std::string name, std::string kind, std::vector<double> x, std::vector<double> f, Interp interp,
            Extrap extrap, std::string source);
  std::string kind() const override { return kind_; }
  double force(double z, double zdot, const double* s) const override;
  std::vector<double> kinks() const override { return x_; }
  double linear_gain() const override { return slope(0.0); }
  bool closed_form() const override { return interp_ == Interp::linear; }
  cplx sidf(double A, double w) const override;
  double slope(double z) const;
  double lower() const { return x_.front(); }
  double upper() const { return x_.back(); }

 private:
  std::size_t segment(double z) const;
  std::string kind_, source_;
  std::vector<double> x_, f_, d_;  // knots, values, knot derivatives
  Interp interp_;
  Extrap extrap_;
};

// The rate of a tabulated law beyond its small-amplitude part: (f'(z) - f'(0)) zdot, i.e.
// d/dt f(z) less the linear damping f'(0) zdot that a model carries in its matrices (a wheelset's
// roll rate from the contact table's roll, whose linear part the linear model needs). Its DFs
// follow from those of f: the first harmonic of d/dt f(z(t)) is the rate of f's first harmonic,
// whose cosine part vanishes for z = B + A sin(wt), so N = jw (N_f - f'(0)); for Gaussian z it
// acts as the damping E[f'(z)] - f'(0) = k_f - f'(0) (Stein's lemma).
class TabulatedRate : public Element {
 public:
  TabulatedRate(std::string name, std::string kind, std::shared_ptr<const Tabulated> law);
  std::string kind() const override { return kind_; }
  bool uses_rate() const override { return true; }
  double force(double z, double zdot, const double* s) const override;
  std::vector<double> kinks() const override { return law_->kinks(); }
  double linear_gain() const override { return 0.0; }
  bool closed_form() const override { return law_->closed_form(); }
  cplx sidf(double A, double w) const override;
  cplx sidf_dA(double A, double w) const override;
  cplx sidf_dw(double A, double w) const override;
  BiasSineDF didf(double B, double A, double w) const override;
  GaussianDF ridf(double m, double sigma, double sigma_dot) const override;
  double slope0() const { return slope0_; }

 private:
  std::string kind_;
  std::shared_ptr<const Tabulated> law_;
  double slope0_;
};

}  // namespace dfcont::elements
