#include "dfcont/core/stability.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace dfcont::core {

Spectrum make_spectrum(Spectrum::Kind kind, std::vector<cplx> values, std::vector<double> margins) {
  Spectrum s;
  s.kind = kind;
  s.values = std::move(values);
  std::sort(margins.begin(), margins.end(), std::greater<>());
  s.unstable = static_cast<int>(std::count_if(margins.begin(), margins.end(), [](double m) { return !(m < 0.0); }));
  s.margins = std::move(margins);
  return s;
}

Spectrum eigenvalue_spectrum(std::vector<cplx> values) {
  std::vector<double> m;
  for (const cplx& v : values) m.push_back(v.real());
  return make_spectrum(Spectrum::Kind::eigenvalues, std::move(values), std::move(m));
}

Spectrum multiplier_spectrum(std::vector<cplx> values) {
  std::vector<double> m;
  for (const cplx& v : values) m.push_back(std::abs(v) - 1.0);
  return make_spectrum(Spectrum::Kind::multipliers, std::move(values), std::move(m));
}

const char* kind_name(Spectrum::Kind k) {
  switch (k) {
    case Spectrum::Kind::eigenvalues: return "eigenvalues";
    case Spectrum::Kind::multipliers: return "multipliers";
    case Spectrum::Kind::none: break;
  }
  return "none";
}

}  // namespace dfcont::core
