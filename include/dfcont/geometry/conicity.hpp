#pragma once
// Equivalent conicity after EN 15302 from a rolling-radius difference Δr(y) (a table, linear
// between its points): the wheelset's kinematic (Klingel) motion y'' = -Δr(y) / (2 e r0) in
// distance travelled is a conservative oscillator. For an amplitude ŷ (half the peak-to-peak
// lateral motion) its turning points y_min and y_max = y_min + 2 ŷ have equal potential, its
// wavelength λ follows from the exact period integral, and tanγe = e r0 (2π/λ)², which does not
// depend on e r0. A cone (Δr = 2 tanγ y) gives tanγ at every amplitude. The oscillation centre
// moves where Δr is not odd (different wheel radii), as the standard's method has it.
#include <string>
#include <vector>

namespace dfcont::geometry {

struct Conicity {
  bool ok = false;
  double amplitude = 0.0;    // ŷ, the table's length unit
  double tan_gamma_e = 0.0;  // equivalent conicity
  double y_min = 0.0, y_max = 0.0;  // turning points
  std::string why;           // when !ok: the table does not reach, or no restoring well
};

class RollingRadiusDifference {
 public:
  // y strictly increasing, at least two points, all finite; errors name `source`.
  RollingRadiusDifference(std::vector<double> y, std::vector<double> dr, std::string source);
  double dr(double y) const;
  // Equivalent conicity at amplitude ŷ > 0.
  Conicity conicity(double amplitude) const;

 private:
  double potential(double y) const;  // the integral of Δr/2 from the first point
  std::vector<double> y_, dr_, G_;
  std::string source_;
};

}  // namespace dfcont::geometry
