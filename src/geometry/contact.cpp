#include "dfcont/geometry/contact.hpp"

#include <algorithm>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>

#include "dfcont/error.hpp"

namespace dfcont::geometry {

double gauge_point(const Profile& rail, double gauge_height) {
  const double target = *std::max_element(rail.z.begin(), rail.z.end()) - gauge_height;
  for (std::size_t i = 0; i + 1 < rail.y.size(); ++i) {
    const double a = rail.z[i] - target, b = rail.z[i + 1] - target;
    if (a == 0.0) return rail.y[i];
    if ((a < 0.0) != (b < 0.0)) return rail.y[i] + (rail.y[i + 1] - rail.y[i]) * a / (a - b);
  }
  throw Error(rail.source + ": the rail does not reach " + fmt(gauge_height) +
              " mm below its top on the gauge side (no gauge point)");
}

ContactGeometry::ContactGeometry(TrackSetup setup) : s_(std::move(setup)) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) throw Error(std::string(what) + " = " + fmt(v) + " must be > 0");
  };
  positive(s_.r0_left, "r0_left"), positive(s_.r0_right, "r0_right"), positive(s_.gauge, "gauge");
  positive(s_.flange_back, "flange_back"), positive(s_.two_point_tol, "two_point_tol");
  const double Xw = 0.5 * s_.flange_back + s_.tape_offset;
  auto side = [&](const Profile& wheel, const Profile& rail, double r0, double sign) {
    Side d{&wheel, r0, sign, Xw, 0.5 * s_.gauge - gauge_point(rail, s_.gauge_height), {}, {}};
    for (std::size_t k = 0; k < rail.y.size(); ++k) {
      const std::size_t i = sign > 0 ? k : rail.y.size() - 1 - k;
      d.rail_Y.push_back(sign * (d.Xr + rail.y[i]));
      d.rail_Z.push_back(rail.z[i]);
    }
    return d;
  };
  sides_ = {side(s_.wheel_left, s_.rail_left, s_.r0_left, 1.0), side(s_.wheel_right, s_.rail_right, s_.r0_right, -1.0)};
}

namespace {

double interp(const std::vector<double>& x, const std::vector<double>& f, std::size_t i, double v) {
  return f[i] + (f[i + 1] - f[i]) * (v - x[i]) / (x[i + 1] - x[i]);
}

// The vertex of the parabola through three samples, kept when it lies between the outer two.
void refine(const double* Y, const double* g, double& Ymin, double& gmin) {
  const double d1 = (g[1] - g[0]) / (Y[1] - Y[0]), d2 = (g[2] - g[1]) / (Y[2] - Y[1]);
  const double c = (d2 - d1) / (Y[2] - Y[0]);
  if (!(c > 0.0)) return;
  const double b = d1 - c * (Y[0] + Y[1]);  // g = a + b Y + c Y^2
  const double v = -b / (2.0 * c);
  if (v <= Y[0] || v >= Y[2]) return;
  gmin = g[0] + d1 * (v - Y[0]) + c * (v - Y[0]) * (v - Y[1]);
  Ymin = v;
}

}  // namespace

ContactGeometry::Gap ContactGeometry::gap(const Side& d, double y, double roll, bool detail) const {
  const Profile& w = *d.wheel;
  const double c = std::cos(roll), sn = std::sin(roll);
  // Wheel points over the rail, in the track frame with the axle at height 0.
  const double margin = 2.0 + std::fabs(sn) * (d.r0 + 60.0);
  const double Ylo = d.rail_Y.front() - margin, Yhi = d.rail_Y.back() + margin;
  std::vector<double> WY, WZ, Ws;
  WY.reserve(w.y.size()), WZ.reserve(w.y.size()), Ws.reserve(w.y.size());
  for (std::size_t k = 0; k < w.y.size(); ++k) {
    const std::size_t i = d.sign > 0 ? k : w.y.size() - 1 - k;
    const double Yw = d.sign * (d.Xw + w.y[i]), Zw = w.z[i] - d.r0;
    const double Y = y + c * Yw - sn * Zw, Z = sn * Yw + c * Zw;
    if (Y < Ylo || Y > Yhi) continue;
    if (!WY.empty() && !(Y > WY.back())) {  // folding back under roll: keep the lower envelope
      if (Z < WZ.back()) WZ.back() = Z, Ws.back() = w.y[i];
      continue;
    }
    WY.push_back(Y), WZ.push_back(Z), Ws.push_back(w.y[i]);
  }
  if (WY.size() < 2) throw Error(w.source + ": the wheel does not reach over its rail at y = " + fmt(y) + " mm");
  const auto& RY = d.rail_Y;
  const auto& RZ = d.rail_Z;
  const double lo = std::max(WY.front(), RY.front()), hi = std::min(WY.back(), RY.back());
  // Gap samples at every vertex of either curve inside the overlap, in increasing Y.
  std::vector<double> SY, Sg;
  SY.reserve(WY.size() + RY.size()), Sg.reserve(WY.size() + RY.size());
  std::size_t i = 0, j = 0;
  while (i < WY.size() && WY[i] < lo) ++i;
  while (j < RY.size() && RY[j] < lo) ++j;
  auto seg = [](const std::vector<double>& x, double v) {
    const auto k = std::upper_bound(x.begin(), x.end(), v) - x.begin() - 1;
    return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(k, 0, static_cast<std::ptrdiff_t>(x.size()) - 2));
  };
  std::size_t wi = seg(WY, lo), ri = seg(RY, lo);
  while (true) {
    const bool w_next = i < WY.size() && WY[i] <= hi, r_next = j < RY.size() && RY[j] <= hi;
    if (!w_next && !r_next) break;
    double Y, gv;
    if (w_next && (!r_next || WY[i] <= RY[j])) {
      Y = WY[i];
      while (ri + 2 < RY.size() && RY[ri + 1] < Y) ++ri;
      gv = WZ[i] - interp(RY, RZ, ri, Y);
      ++i;
    } else {
      Y = RY[j];
      while (wi + 2 < WY.size() && WY[wi + 1] < Y) ++wi;
      gv = interp(WY, WZ, wi, Y) - RZ[j];
      ++j;
    }
    SY.push_back(Y), Sg.push_back(gv);
  }
  if (SY.size() < 3) throw Error(w.source + ": the wheel and rail overlap over fewer than three points at y = " + fmt(y) + " mm");
  const std::size_t k = static_cast<std::size_t>(std::min_element(Sg.begin(), Sg.end()) - Sg.begin());
  Gap out;
  out.g = Sg[k], out.Y = SY[k];
  if (k > 0 && k + 1 < SY.size()) refine(&SY[k - 1], &Sg[k - 1], out.Y, out.g);
  if (!detail) return out;
  out.wheel_y = interp(WY, Ws, seg(WY, out.Y), out.Y);
  // A second contact: another run of samples within two_point_tol of the minimum, clear of the first.
  double best = 0.0, bestY = 0.0;
  bool found = false;
  for (std::size_t a = 0; a < Sg.size();) {
    if (Sg[a] - out.g >= s_.two_point_tol) { ++a; continue; }
    std::size_t m = a;
    for (; a < Sg.size() && Sg[a] - out.g < s_.two_point_tol; ++a)
      if (Sg[a] < Sg[m]) m = a;
    if (std::fabs(SY[m] - out.Y) > 1.0 && (!found || Sg[m] < best)) best = Sg[m], bestY = SY[m], found = true;
  }
  if (found) {
    out.points = 2;
    out.second_gap = best - out.g;
    out.second_wheel_y = interp(WY, Ws, seg(WY, bestY), bestY);
  }
  return out;
}

ContactState ContactGeometry::solve(double y, double guess) const {
  if (!s_.roll) {
    ContactState st;
    st.y = y;
    fill_sides(st);
    return st;
  }
  auto f = [&](double roll) { return gap(sides_[0], y, roll, false).g - gap(sides_[1], y, roll, false).g; };
  // f rises with the roll (the left wheel lifts, the right one sinks): widen a bracket around the guess.
  double step = 1e-3, a = guess - step, b = guess + step, fa = f(a), fb = f(b);
  while (fa > 0.0 || fb < 0.0) {
    step *= 2.0;
    if (step > 0.5) throw Error("no rigid contact on both wheels at y = " + fmt(y) + " mm (roll search failed)");
    if (fa > 0.0) a = guess - step, fa = f(a);
    if (fb < 0.0) b = guess + step, fb = f(b);
  }
  double roll = a;
  if (fa != 0.0 && fb != 0.0) {
    std::uintmax_t it = 100;
    const auto r = boost::math::tools::toms748_solve(f, a, b, fa, fb, boost::math::tools::eps_tolerance<double>(48), it);
    roll = 0.5 * (r.first + r.second);
  } else if (fb == 0.0) {
    roll = b;
  }
  ContactState st;
  st.y = y, st.roll = roll;
  fill_sides(st);
  return st;
}

void ContactGeometry::fill_sides(ContactState& st) const {
  auto fill = [&](const Side& d, ContactSide& c) {
    const Gap g = gap(d, st.y, st.roll, true);
    const Profile& w = *d.wheel;
    c.wheel_y = g.wheel_y;
    c.rail_y = d.sign * g.Y - d.Xr;
    c.radius = d.r0 - w.z_at(g.wheel_y);
    c.angle = std::atan(w.slope_at(g.wheel_y));
    c.track_angle = c.angle + d.sign * st.roll;
    c.points = g.points, c.second_wheel_y = g.second_wheel_y, c.second_gap = g.second_gap;
  };
  fill(sides_[0], st.left);
  fill(sides_[1], st.right);
}

std::vector<ContactState> ContactGeometry::table(const std::vector<double>& ys) const {
  std::vector<ContactState> out;
  out.reserve(ys.size());
  double guess = 0.0;
  for (double y : ys) {
    out.push_back(solve(y, guess));
    guess = out.back().roll;
  }
  return out;
}

}  // namespace dfcont::geometry
