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
    Side d{&wheel, r0, sign, Xw, 0.5 * s_.gauge - gauge_point(rail, s_.gauge_height), {}, {}, {}, {}};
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

ContactGeometry::Gap ContactGeometry::gap(const Side& d, double y, double roll, const Window* window) const {
  const Profile& w = *d.wheel;
  const double c = std::cos(roll), sn = std::sin(roll);
  // Wheel points over the rail (or the window), in the track frame with the axle at height 0.
  const double margin = 2.0 + std::fabs(sn) * (d.r0 + 60.0);
  double Ylo = d.rail_Y.front() - margin, Yhi = d.rail_Y.back() + margin;
  if (window) Ylo = std::max(Ylo, window->lo), Yhi = std::min(Yhi, window->hi);
  // Scratch reused across calls (a table makes thousands); one set per thread.
  thread_local std::vector<double> tWY, tWZ, tWs, tSY, tSg;
  auto &WY = tWY, &WZ = tWZ, &Ws = tWs, &SY = tSY, &Sg = tSg;  // the TLS lookups once
  WY.clear(), WZ.clear(), Ws.clear(), SY.clear(), Sg.clear();
  // Only the wheel points that can lie over the rail (roll moves them by less than the margin).
  const double s_lo = d.sign > 0 ? Ylo - y - d.Xw - margin : -(Yhi - y) - d.Xw - margin;
  const double s_hi = d.sign > 0 ? Yhi - y - d.Xw + margin : -(Ylo - y) - d.Xw + margin;
  const std::size_t i0 = static_cast<std::size_t>(std::lower_bound(w.y.begin(), w.y.end(), s_lo) - w.y.begin());
  const std::size_t i1 = static_cast<std::size_t>(std::upper_bound(w.y.begin(), w.y.end(), s_hi) - w.y.begin());
  for (std::size_t k = i0; k < i1; ++k) {
    const std::size_t i = d.sign > 0 ? k : i0 + i1 - 1 - k;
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
  double lo = std::max(WY.front(), RY.front()), hi = std::min(WY.back(), RY.back());
  if (window) lo = std::max(lo, window->lo), hi = std::min(hi, window->hi);
  // Gap samples at every vertex of either curve inside the overlap, in increasing Y.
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
  // dg/droll with the contact held (envelope theorem): the wheel point rises by (Y - y) per
  // radian and moves by -Z laterally under a rail of slope dZr/dY.
  const std::size_t rs = seg(RY, out.Y);
  const double rail_slope = (RZ[rs + 1] - RZ[rs]) / (RY[rs + 1] - RY[rs]);
  out.dg = (out.Y - y) + rail_slope * interp(WY, WZ, seg(WY, out.Y), out.Y);
  out.wheel_y = interp(WY, Ws, seg(WY, out.Y), out.Y);
  // A second contact: another run of samples within two_point_tol of the minimum, clear of the first.
  out.near_lo = out.near_hi = out.Y;
  for (std::size_t a = 0; a < Sg.size(); ++a)
    if (Sg[a] - out.g < kNear) out.near_lo = std::min(out.near_lo, SY[a]), out.near_hi = std::max(out.near_hi, SY[a]);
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

// Circle j of the wheel (radius r_j, at Yw_j along the axle) yawed by psi projects along the
// track onto an ellipse of half width r_j |sin psi| about Yb_j = Yw_j cos psi; at Y its lowest
// point is Z = -r_j sqrt(1 - u^2), u = (Y - Yb_j) / (r_j |sin psi|), and lies at
// X = (Y - Yb_j) / tan(psi) - Yb_j tan(psi) along the track. The projection is sampled at every
// circle's bottom Yb_i.
ContactGeometry::Side ContactGeometry::yawed(const Side& d, double psi, Profile& storage) {
  const Profile& w = *d.wheel;
  const double c = std::cos(psi), t = std::tan(psi), sn = std::fabs(std::sin(psi));
  const std::size_t n = w.y.size();
  std::vector<double> Yb(n), r(n);
  for (std::size_t i = 0; i < n; ++i) Yb[i] = c * d.sign * (d.Xw + w.y[i]), r[i] = d.r0 - w.z[i];
  const double reach = *std::max_element(r.begin(), r.end()) * sn;
  Side e = d;
  storage = {std::vector<double>(n), std::vector<double>(n), w.source};
  e.radius.resize(n), e.x.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double Z = -r[i];
    e.radius[i] = r[i], e.x[i] = -Yb[i] * t;  // the circle's own bottom
    auto consider = [&](std::size_t j) {
      const double dY = Yb[i] - Yb[j], u = dY / (r[j] * sn);
      if (std::fabs(u) >= 1.0) return;
      const double Zj = -r[j] * std::sqrt(1.0 - u * u);
      if (Zj < Z) Z = Zj, e.radius[i] = r[j], e.x[i] = dY / t - Yb[j] * t;
    };
    for (std::size_t j = i; j-- > 0 && std::fabs(Yb[i] - Yb[j]) < reach;) consider(j);
    for (std::size_t j = i + 1; j < n && std::fabs(Yb[i] - Yb[j]) < reach; ++j) consider(j);
    storage.y[i] = d.sign * Yb[i] - d.Xw;
    storage.z[i] = d.r0 + Z;
  }
  e.wheel = &storage;
  return e;
}

ContactState ContactGeometry::solve(double y, double guess) const {
  ContactState st;
  st.y = y;
  st.yaw = s_.yaw_at(y);
  Profile wl_yawed, wr_yawed;
  Sides yawed_sides;
  if (st.yaw != 0.0) yawed_sides = {yawed(sides_[0], st.yaw, wl_yawed), yawed(sides_[1], st.yaw, wr_yawed)};
  const Sides& sd = st.yaw == 0.0 ? sides_ : yawed_sides;
  Gap l, r;
  if (!s_.roll) {
    l = gap(sd[0], y, 0.0), r = gap(sd[1], y, 0.0);
  } else {
    // Newton on the stretches near each gap minimum (where a small roll can move the contact),
    // then one full evaluation to confirm; full evaluations only when that fails.
    st.roll = guess;
    l = gap(sd[0], y, guess), r = gap(sd[1], y, guess);
    const Window wl{l.near_lo - kWindow, l.near_hi + kWindow}, wr{r.near_lo - kWindow, r.near_hi + kWindow};
    bool ok = newton_roll(sd, y, st.roll, l, r, &wl, &wr);
    if (ok) {
      l = gap(sd[0], y, st.roll), r = gap(sd[1], y, st.roll);
      ok = std::fabs(l.g - r.g) <= kGapTol;
    }
    if (!ok) st.roll = guess, ok = newton_roll(sd, y, st.roll, l, r);
    if (!ok) {
      st.roll = bracketed_roll(sd, y, guess);
      l = gap(sd[0], y, st.roll), r = gap(sd[1], y, st.roll);
    }
  }
  fill_sides(sd, st, l, r);
  return st;
}

// Newton on gap_left - gap_right = 0 (it rises with the roll), kept inside the bracket its
// signs give; false when it does not converge (a contact jump in the way).
bool ContactGeometry::newton_roll(const Sides& sd, double y, double& roll, Gap& l, Gap& r, const Window* wl,
                                  const Window* wr) const {
  double lo = -kMaxRoll, hi = kMaxRoll, prev = 0.0, f_prev = 0.0;
  for (int it = 0; it < 40; ++it) {
    if (it > 0 || !wl) l = gap(sd[0], y, roll, wl), r = gap(sd[1], y, roll, wr);  // else: given
    const double f = l.g - r.g;
    if (std::fabs(f) <= kGapTol) return true;
    // The held-contact slope first, then secants (on a flange the contact slides under the roll).
    double df = l.dg - r.dg;
    if (it > 0 && roll != prev) {
      const double secant = (f - f_prev) / (roll - prev);
      if (secant > 0.0) df = secant;
    }
    prev = roll, f_prev = f;
    (f > 0.0 ? hi : lo) = roll;
    double next = df > 0.0 ? roll - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    roll = next;
  }
  return false;
}

double ContactGeometry::bracketed_roll(const Sides& sd, double y, double guess) const {
  auto f = [&](double roll) { return gap(sd[0], y, roll).g - gap(sd[1], y, roll).g; };
  double step = 1e-3, a = guess - step, b = guess + step, fa = f(a), fb = f(b);
  while (fa > 0.0 || fb < 0.0) {
    step *= 2.0;
    if (step > kMaxRoll) throw Error("no rigid contact on both wheels at y = " + fmt(y) + " mm (roll search failed)");
    if (fa > 0.0) a = guess - step, fa = f(a);
    if (fb < 0.0) b = guess + step, fb = f(b);
  }
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  std::uintmax_t it = 100;
  const auto r = boost::math::tools::toms748_solve(f, a, b, fa, fb, boost::math::tools::eps_tolerance<double>(48), it);
  return 0.5 * (r.first + r.second);
}

void ContactGeometry::fill_sides(const Sides& sd, ContactState& st, const Gap& gl, const Gap& gr) const {
  auto fill = [&](const Side& d, ContactSide& c) {
    const Gap& g = d.sign > 0 ? gl : gr;
    const Profile& w = *d.wheel;
    c.wheel_y = g.wheel_y;
    c.rail_y = d.sign * g.Y - d.Xr;
    c.radius = d.r0 - w.z_at(g.wheel_y);
    if (!d.radius.empty()) {  // yawed: the radius of the circle that touches, and where
      const Profile rad{w.y, d.radius, w.source}, xs{w.y, d.x, w.source};
      c.radius = rad.z_at(g.wheel_y), c.x = xs.z_at(g.wheel_y);
    }
    c.angle = std::atan(w.slope_at(g.wheel_y));
    c.track_angle = c.angle + d.sign * st.roll;
    c.points = g.points, c.second_wheel_y = g.second_wheel_y, c.second_gap = g.second_gap;
  };
  fill(sd[0], st.left);
  fill(sd[1], st.right);
  st.residual = s_.roll ? std::fabs(gl.g - gr.g) : 0.0;
}

std::vector<ContactState> ContactGeometry::table(const std::vector<double>& ys) const {
  std::vector<ContactState> out;
  out.reserve(ys.size());
  for (double y : ys) {
    // Seed with the line through the last two rolls (the roll is smooth between contact jumps).
    const std::size_t n = out.size();
    const double guess = n >= 2   ? out[n - 1].roll + (out[n - 1].roll - out[n - 2].roll) * (y - out[n - 1].y) /
                                                      (out[n - 1].y - out[n - 2].y)
                         : n == 1 ? out[0].roll
                                  : 0.0;
    out.push_back(solve(y, guess));
  }
  return out;
}

}  // namespace dfcont::geometry
