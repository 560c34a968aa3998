#pragma once
// Rigid wheel/rail contact of a wheelset on straight track: for a lateral wheelset
// displacement y (and a yaw angle psi) the wheelset's roll is the one at which both wheels
// touch their rails at once; each contact is the minimum of the vertical gap between the wheel
// and the rail, found on the merged vertices of both polylines and refined by a parabola through
// its neighbours. A yawed wheel meets the prismatic rail where its surface, projected along the
// track, is lowest: each wheel is replaced by that projection (the lower envelope of its yawed
// circles), and the contact moves along the track (x). Sides follow the seed: y is positive
// towards the left rail, dr = r_left - r_right, and the roll phi is positive when it raises the
// left wheel.
#include <string>
#include <vector>

#include "dfcont/geometry/profile.hpp"

namespace dfcont::geometry {

struct TrackSetup {
  Profile wheel_left, wheel_right, rail_left, rail_right;  // each in its own local frame
  double r0_left = 460.0, r0_right = 460.0;  // tape-circle radii, mm
  double gauge = 1435.0;                     // between the gauge points, mm
  double gauge_height = 14.0;                // gauge point below the rail top, mm
  double flange_back = 1360.0;               // between the wheels' back faces, mm
  double tape_offset = 70.0;                 // back face to tape circle, mm
  double two_point_tol = 0.01;               // a second gap minimum this close is a second contact, mm
  bool roll = true;                          // false: the wheelset kept level (each wheel drops alone)
  double yaw = 0.0, yaw_per_mm = 0.0;        // wheelset yaw psi = yaw + yaw_per_mm y, rad (and rad/mm)
  double yaw_at(double y) const { return yaw + yaw_per_mm * y; }
};

struct ContactSide {
  double radius = 0.0;        // rolling radius, mm
  double wheel_y = 0.0;       // contact on the wheel profile (its local y), mm
  double rail_y = 0.0;        // contact on the rail profile (its local y), mm
  double angle = 0.0;         // contact angle in the wheelset frame (the wheel's slope), rad
  double track_angle = 0.0;   // the same in the track frame (roll included), rad
  double x = 0.0;             // contact ahead of the axle along the track (yaw), mm
  int points = 1;             // 2: a second contact within two_point_tol
  double second_wheel_y = 0.0, second_gap = 0.0;
};

struct ContactState {
  double y = 0.0, roll = 0.0;  // mm, rad
  double yaw = 0.0;            // rad
  double residual = 0.0;       // |gap left - gap right| at that roll, mm (0 for a level wheelset)
  ContactSide left, right;
  double dr() const { return left.radius - right.radius; }
};

class ContactGeometry {
 public:
  explicit ContactGeometry(TrackSetup setup);
  // The contact at lateral displacement y (mm); `roll_guess` seeds the roll search.
  ContactState solve(double y, double roll_guess = 0.0) const;
  std::vector<ContactState> table(const std::vector<double>& ys) const;  // each seeded by the last
  const TrackSetup& setup() const { return s_; }

 private:
  struct Side {  // one wheel over its rail: sign +1 for the left (y > 0) side, -1 for the right
    const Profile* wheel;
    double r0, sign, Xw, Xr;
    std::vector<double> rail_Y, rail_Z;  // the rail in the track frame, Y increasing
    // A yawed wheel's projection: per point of `wheel`, the radius of the circle that gives it and
    // where along the track it lies (empty without yaw).
    std::vector<double> radius, x;
  };
  using Sides = std::vector<Side>;  // left, right
  // A wheel yawed by psi, projected along the track: the lower envelope of its circles.
  static Side yawed(const Side& d, double psi, Profile& storage);
  struct Gap {  // the smallest vertical wheel-rail gap with the axle at height 0
    double g = 0.0, dg = 0.0, Y = 0.0, wheel_y = 0.0;  // gap, its roll derivative, where
    double near_lo = 0.0, near_hi = 0.0;                // Y extent of the gaps within kNear of it
    int points = 1;
    double second_wheel_y = 0.0, second_gap = 0.0;
  };
  struct Window {
    double lo, hi;  // track Y
  };
  Gap gap(const Side& side, double y, double roll, const Window* window = nullptr) const;
  void fill_sides(const Sides& sd, ContactState& st, const Gap& left, const Gap& right) const;  // from the gaps at st.roll
  // From `left`, `right` (already evaluated at roll) when windows are given.
  bool newton_roll(const Sides& sd, double y, double& roll, Gap& left, Gap& right, const Window* wl = nullptr,
                   const Window* wr = nullptr) const;
  double bracketed_roll(const Sides& sd, double y, double guess) const;
  static constexpr double kMaxRoll = 0.5;   // rad: no wheelset rolls further
  static constexpr double kGapTol = 1e-10;  // mm: both wheels touch
  static constexpr double kNear = 0.2;      // mm: gaps this close to the minimum may take over under roll
  static constexpr double kWindow = 2.0;    // mm: margin of the Newton windows
  TrackSetup s_;
  Sides sides_;
};

// A point's rail gauge point: the innermost point of the rail `gauge_height` below its top.
double gauge_point(const Profile& rail, double gauge_height);

}  // namespace dfcont::geometry
