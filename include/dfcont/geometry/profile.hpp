#pragma once
// Wheel and rail cross-section profiles as polylines in millimetres. Every profile is held in
// one local frame: y lateral, negative towards the track centre (the wheel's flange side, the
// rail's gauge face), z up. A wheel's y = 0 is its tape circle and z its radial offset from the
// tape circle (rolling radius r0 - z); a rail's origin is arbitrary (placed by its gauge point).
#include <string>
#include <vector>

namespace dfcont::geometry {

struct Profile {
  std::vector<double> y, z;  // mm, y strictly increasing
  std::string source;        // for messages

  double z_at(double y) const;      // linear between points, clamped at the ends
  double slope_at(double y) const;  // dz/dy, the point slopes (central differences) interpolated
};

// How a point table is oriented relative to the local frame.
struct Orientation {
  bool z_down = false;  // table z positive downwards
  bool mirror = false;  // table y positive towards the track centre
};

// From points in any order along the curve: oriented, sorted by y; where the curve is vertical
// or folds back (y not increasing) the envelope that can touch the mating surface is kept
// (the upper one for a rail, the lower one for a wheel). Errors name `source`.
Profile make_profile(std::vector<double> y, std::vector<double> z, Orientation o, bool rail, std::string source);
// A CSV table: columns named y and z (or y_mm, z_mm), else the first two.
Profile read_profile(const std::string& path, Orientation o, bool rail);

// Most points an analytic profile is sampled at (130 mm at 0.01 mm is 13 001).
inline constexpr int kMaxProfilePoints = 200000;

// The S1002 wheel (sections A-H, ../shared/data/profiles/s1002_coefficients.csv) sampled every
// `step` mm over its range -70 <= y <= 60.
Profile s1002_wheel(double step = 0.1);
// The UIC60 (60E1) rail head from its arcs (R300, R80, R13, 1:20 flank), un-inclined, crown at
// the origin, sampled every `step` mm over |y| <= 37.
Profile uic60_rail(double step = 0.1);
// A rail turned by atan(slope) so that its top faces the track centre (1:40 is slope 0.025).
Profile inclined(const Profile& rail, double slope);

}  // namespace dfcont::geometry
