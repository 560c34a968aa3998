#include "dfcont/geometry/profile.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "dfcont/error.hpp"
#include "dfcont/io/table.hpp"

namespace dfcont::geometry {

namespace {

std::size_t segment(const std::vector<double>& y, double v) {
  const auto i = std::upper_bound(y.begin(), y.end(), v) - y.begin() - 1;
  return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i, 0, static_cast<std::ptrdiff_t>(y.size()) - 2));
}

// S1002 radial offset F(y) from the tape circle (positive = larger radius), flange at y < 0.
double s1002_F(double y) {
  if (y >= 32.15796) return 1.36432364 - 0.066666667 * y;  // A
  if (y >= -26.0) {                                         // B
    static constexpr std::array<double, 9> c = {0.0,           -0.03358537058, 0.001565681624,
                                                -2.810427944e-05, 5.844240864e-08, -1.562379023e-08,
                                                5.309217349e-15, -5.957839843e-12, 2.646656573e-13};
    double f = 0.0;
    for (std::size_t k = c.size(); k-- > 0;) f = f * y + c[k];
    return f;
  }
  if (y >= -35.0) {  // C
    static constexpr std::array<double, 8> c = {4320.221063,    1038.384026,    106.5501873,   6.051367875,
                                                0.2054332446,   0.004169739389, 4.687195829e-05, 2.25275554e-07};
    double f = 0.0;
    for (std::size_t k = c.size(); k-- > 0;) f = f * y + c[k];
    return -f;
  }
  auto arc = [y](double A, double B, double C, double s) { return A + s * std::sqrt(std::max(0.0, B * B - (y + C) * (y + C))); };
  if (y >= -38.426669071) return arc(16.446, 13.0, 26.210665, -1.0);  // D, concave
  if (y >= -39.764473993) return -93.576667419 - 2.747477419 * y;     // E
  if (y >= -49.662510381) return arc(8.83492413, 20.0, 58.558326413, 1.0);  // F
  if (y >= -62.764705882) return arc(16.0, 12.0, 55.0, 1.0);                // G
  return arc(9.519259302, 20.5, 49.5, 1.0);                                 // H
}

// UIC60 head depth below the crown for y >= 0 (arcs R300, R80, R13 tangent, then the flank).
double uic60_depth(double y) {
  auto arc = [y](double R, double yc, double zc) { return zc - std::sqrt(std::max(0.0, R * R - (y - yc) * (y - yc))); };
  if (y <= 10.228) return arc(300.0, 0.0, 300.0);
  if (y <= 26.0265) return arc(80.0, 7.500533, 80.127896);
  if (y <= 36.0) return arc(13.0, 23.016030, 14.949147);
  return 14.303753 + 20.0 * (y - 36.0);
}

std::vector<double> grid(double from, double to, double step, const char* what) {
  // The count as a double first: a tiny step must not overflow the int (1e-9 mm gave 1.4e11).
  const double count = std::ceil((to - from) / step - 1e-9);
  if (!(step > 0.0) || !std::isfinite(step) || !(count <= kMaxProfilePoints))
    throw Error(std::string(what) + ": sampling step " + fmt(step) + " mm must be > 0 and give at most " +
                std::to_string(kMaxProfilePoints) + " points");
  const int n = static_cast<int>(count);
  std::vector<double> v(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) v[static_cast<std::size_t>(i)] = i == n ? to : from + step * i;
  return v;
}

}  // namespace

double Profile::z_at(double v) const {
  const std::size_t i = segment(y, v);
  const double t = std::clamp((v - y[i]) / (y[i + 1] - y[i]), 0.0, 1.0);
  return z[i] + t * (z[i + 1] - z[i]);
}

double Profile::slope_at(double v) const {
  const std::size_t i = segment(y, v);
  auto point_slope = [&](std::size_t k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(k + 1, y.size() - 1);
    return (z[b] - z[a]) / (y[b] - y[a]);
  };
  const double t = std::clamp((v - y[i]) / (y[i + 1] - y[i]), 0.0, 1.0);
  return point_slope(i) + t * (point_slope(i + 1) - point_slope(i));
}

Profile make_profile(std::vector<double> y, std::vector<double> z, Orientation o, bool rail, std::string source) {
  if (y.size() != z.size() || y.size() < 3) throw Error(source + ": a profile needs at least three (y, z) points");
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!std::isfinite(y[i]) || !std::isfinite(z[i])) throw Error(source + ": point " + std::to_string(i + 1) + " is not finite");
    if (o.mirror) y[i] = -y[i];
    if (o.z_down) z[i] = -z[i];
  }
  if (y.front() > y.back()) {
    std::reverse(y.begin(), y.end());
    std::reverse(z.begin(), z.end());
  }
  Profile p;
  p.source = std::move(source);
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!p.y.empty() && !(y[i] > p.y.back())) {
      // Vertical or folding back: keep the extreme z at the last kept y (the touching envelope).
      if (rail ? z[i] > p.z.back() : z[i] < p.z.back()) p.z.back() = z[i];
      continue;
    }
    p.y.push_back(y[i]);
    p.z.push_back(z[i]);
  }
  if (p.y.size() < 3) throw Error(p.source + ": fewer than three points with increasing y");
  return p;
}

Profile read_profile(const std::string& path, Orientation o, bool rail) {
  const io::Table t = io::read_table(path);
  auto pick = [&](const char* a, const char* b, std::size_t fallback) -> const std::vector<double>& {
    for (const char* n : {a, b})
      if (std::find(t.names.begin(), t.names.end(), n) != t.names.end()) return t.column(n);
    if (t.names.size() < 2) throw Error(path + ": a profile table needs two columns (y, z)");
    return t.column(t.names[fallback]);
  };
  return make_profile(pick("y", "y_mm", 0), pick("z", "z_mm", 1), o, rail, path);
}

Profile s1002_wheel(double step) {
  std::vector<double> y = grid(-70.0, 60.0, step, "s1002"), z(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) z[i] = -s1002_F(y[i]);
  return make_profile(std::move(y), std::move(z), {}, false, "S1002 (analytic)");
}

Profile uic60_rail(double step) {
  std::vector<double> y = grid(-37.0, 37.0, step, "uic60"), z(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) z[i] = -uic60_depth(std::fabs(y[i]));
  return make_profile(std::move(y), std::move(z), {}, true, "UIC60 (arcs)");
}

Profile inclined(const Profile& rail, double slope) {
  const double a = std::atan(slope), c = std::cos(a), s = std::sin(a);
  std::vector<double> y(rail.y.size()), z(rail.y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    y[i] = c * rail.y[i] - s * rail.z[i];
    z[i] = s * rail.y[i] + c * rail.z[i];
  }
  return make_profile(std::move(y), std::move(z), {}, true, rail.source + " inclined " + fmt(slope));
}

}  // namespace dfcont::geometry
