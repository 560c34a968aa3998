#include "dfcont/models/track_spectra.hpp"

#include "dfcont/error.hpp"

namespace dfcont::models {

double ErriB176::operator()(double W) const {
  return A * Omega_c * Omega_c / ((W * W + Omega_r * Omega_r) * (W * W + Omega_c * Omega_c));
}

ErriB176 erri_b176(const std::string& level, const std::string& direction) {
  const bool high = level == "high", lat = direction == "lateral";
  if ((level != "high" && level != "low") || (direction != "lateral" && direction != "vertical"))
    throw Error("ERRI B176 spectrum: level '" + level + "' must be high or low, direction '" + direction +
                "' lateral or vertical");
  return {high ? (lat ? 6.125e-7 : 1.080e-6) : (lat ? 2.119e-7 : 4.032e-7)};
}

double FraClass::operator()(double W) const {
  if (W < Omega_min || W <= 0.0) return 0.0;
  return 1e-4 * k * A * Omega_c * Omega_c / (W * W * (W * W + Omega_c * Omega_c));  // cm^2 -> m^2
}

FraClass fra_class(int c, const std::string& direction) {
  static const double Aa[] = {3.3634, 1.2107, 0.4128, 0.3027, 0.0762, 0.0339};
  static const double Av[] = {1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339};
  if (c < 1 || c > 6) throw Error("FRA track class " + std::to_string(c) + " must be 1 to 6");
  if (direction != "alignment" && direction != "profile")
    throw Error("FRA spectrum: direction '" + direction + "' must be alignment or profile");
  return {direction == "alignment" ? Aa[c - 1] : Av[c - 1]};
}

std::function<double(double)> in_model_units(std::function<double(double)> S, double l) {
  if (!(l > 0.0)) throw Error("track spectrum: the model length unit must be > 0 metres");
  // S_L(W_L) dW_L = S_m(W_m) dW_m with W_m = W_L / l, lengths^2 divided by l^2.
  return [S = std::move(S), l](double W) { return S(W / l) / (l * l * l); };
}

}  // namespace dfcont::models
