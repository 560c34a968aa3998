#pragma once
// A law f(z) given as a table: strictly increasing grid, linear or monotone
// cubic (Fritsch-Carlson PCHIP) interpolation, and a declared extrapolation.
// With linear interpolation its SIDF is closed form (exact for the piecewise-linear law);
// the other DFs, and PCHIP tables, come from the numeric path split at the knots.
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

}  // namespace dfcont::elements
