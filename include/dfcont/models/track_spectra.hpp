#pragma once
// Track irregularity spectra as functions of the wavenumber Omega (rad per length), one-sided,
// in SI (m^2 / (rad/m)), and their conversion to a model's length unit. Sources:
// ERRI B176 (ORE B176) high/low level; FRA track classes 1-6 (Hamid et al., k = 0.25, cm^2 in the
// source); `shared/notes/rail-reference.md` section 3 lists the constants.
#include <functional>
#include <string>

namespace dfcont::models {

struct ErriB176 {
  double A, Omega_c = 0.8246, Omega_r = 0.0206;  // m rad, rad/m
  double operator()(double Omega) const;           // m^2/(rad/m)
};
ErriB176 erri_b176(const std::string& level, const std::string& direction);  // high|low, lateral|vertical

struct FraClass {
  double A, Omega_c = 0.8245, k = 0.25;  // cm^2 rad/m, rad/m
  double Omega_min = 0.0;                // below it zero: the formula's 1/Omega^2 is not integrable
  double operator()(double Omega) const; // m^2/(rad/m)
};
FraClass fra_class(int track_class, const std::string& direction);  // alignment | profile

// S in model units per (rad per model length), for a model length unit of `metres` metres.
std::function<double(double)> in_model_units(std::function<double(double)> S_si, double metres);

}  // namespace dfcont::models
