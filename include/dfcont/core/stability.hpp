#pragma once
// One stability interface for every method: Table 4-1 (DF limit cycles), the slow flow (forced
// response), Floquet multipliers (simulated or exact periodic orbits). Each returns a spectrum,
// its kind and the unstable count; the tracer evaluates it at every point and locates changes.
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <utility>
#include <vector>

namespace dfcont::core {

using cplx = std::complex<double>;

struct Spectrum {
  enum class Kind { none, eigenvalues, multipliers };
  Kind kind = Kind::none;
  std::vector<cplx> values;  // eigenvalues, or multipliers without the trivial one
  // Stability margins, sorted decreasing: one real number per direction considered, < 0 stable
  // (real parts; |multiplier| - 1). `unstable` counts the margins >= 0. A change of the count
  // between two points is located as the zero of the margin at the smaller count's index,
  // which is continuous along the branch.
  std::vector<double> margins;
  int unstable = 0;
  // Size of a margin that is round-off for the method (0: unknown). A change of the count
  // between margins this small is located no finer.
  double resolution = 0.0;
  // Method-specific numbers with names, written beside the verdict (e.g. Table 4-1's real parts).
  std::vector<std::pair<std::string, double>> diagnostics;
  bool known() const { return kind != Kind::none; }
  bool stable() const { return known() && unstable == 0; }
};

// Sorts the margins and counts the unstable ones.
Spectrum make_spectrum(Spectrum::Kind kind, std::vector<cplx> values, std::vector<double> margins);
// Eigenvalues: margins are the real parts.
Spectrum eigenvalue_spectrum(std::vector<cplx> values);
// Floquet multipliers (without the trivial one): margins are |mu| - 1.
Spectrum multiplier_spectrum(std::vector<cplx> values);
const char* kind_name(Spectrum::Kind k);

class Stability {
 public:
  virtual ~Stability() = default;
  virtual std::string name() const = 0;  // "table 4-1", "slow flow", "floquet"
  virtual Spectrum operator()(const Eigen::VectorXd& x) const = 0;
};

}  // namespace dfcont::core
