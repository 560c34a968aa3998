#pragma once
// Adaptive Gauss-Kronrod (7/15) quadrature. Describing functions of
// piecewise-smooth laws are integrated piece by piece between breakpoints, where
// each piece is smooth and the rule converges geometrically.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <vector>

namespace dfcont::numerics {

inline double magnitude(double v) { return std::fabs(v); }
inline double magnitude(std::complex<double> v) { return std::abs(v); }
// Vector-valued integrands (several spectral moments from one transfer-function solve).
template <class D>
double magnitude(const Eigen::MatrixBase<D>& v) {
  return v.size() ? v.cwiseAbs().maxCoeff() : 0.0;
}
template <std::size_t N>
double magnitude(const std::array<double, N>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}
template <std::size_t N>
std::array<double, N> operator*(double s, std::array<double, N> v) {
  for (double& x : v) x *= s;
  return v;
}
template <std::size_t N>
std::array<double, N>& operator+=(std::array<double, N>& a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i) a[i] += b[i];
  return a;
}
template <std::size_t N>
std::array<double, N> operator-(std::array<double, N> a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i) a[i] -= b[i];
  return a;
}

struct QuadOptions {
  double abs_tol = 1e-15;
  double rel_tol = 1e-14;
  int max_intervals = 400;  // per integral (per piece in integrate_pieces)
};

namespace detail {
inline constexpr std::array<double, 8> kXgk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
inline constexpr std::array<double, 8> kWgk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
inline constexpr std::array<double, 4> kWg = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

template <class F, class V>
void gk15(const F& f, double a, double b, V& kronrod, V& gauss) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  V fc = f(c);
  kronrod = kWgk[7] * fc;
  gauss = kWg[3] * fc;
  for (int i = 0; i < 7; ++i) {
    V sum = f(c - h * kXgk[i]);
    sum += f(c + h * kXgk[i]);
    kronrod += kWgk[i] * sum;
    if (i % 2 == 1) gauss += kWg[i / 2] * sum;
  }
  kronrod = h * kronrod;
  gauss = h * gauss;
}

// Global adaptive scheme (as QUADPACK QAG): split the interval with the largest
// error until the summed error meets the tolerance or the interval budget is spent.
template <class F, class V>
V adapt(const F& f, double a, double b, const QuadOptions& o) {
  struct Piece {
    double a, b, err;
    V val;
  };
  std::vector<Piece> pieces;
  auto make = [&](double lo, double hi) {
    V k, g;
    gk15(f, lo, hi, k, g);
    return Piece{lo, hi, magnitude(k - g), k};
  };
  pieces.push_back(make(a, b));
  for (int it = 0; it < o.max_intervals; ++it) {
    V total = pieces[0].val;
    double err = pieces[0].err;
    std::size_t worst = 0;
    for (std::size_t i = 1; i < pieces.size(); ++i) {
      total += pieces[i].val;
      err += pieces[i].err;
      if (pieces[i].err > pieces[worst].err) worst = i;
    }
    if (err <= std::max(o.abs_tol, o.rel_tol * magnitude(total))) break;
    const Piece w = pieces[worst];
    const double m = 0.5 * (w.a + w.b);
    if (!(m > w.a && m < w.b)) break;  // interval no longer divisible in floating point
    pieces[worst] = make(w.a, m);
    pieces.push_back(make(m, w.b));
  }
  V total = pieces[0].val;
  for (std::size_t i = 1; i < pieces.size(); ++i) total += pieces[i].val;
  return total;
}
}  // namespace detail

// Integral of f over [a, b].
template <class V, class F>
V integrate(const F& f, double a, double b, const QuadOptions& o = {}) {
  return detail::adapt<F, V>(f, a, b, o);
}

// Integral over [a, b] split at the given interior points (unsorted, may repeat or fall outside).
template <class V, class F>
V integrate_pieces(const F& f, double a, double b, std::vector<double> cuts, const QuadOptions& o = {}) {
  std::erase_if(cuts, [&](double c) { return !(c > a && c < b); });
  cuts.push_back(a);
  cuts.push_back(b);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  V total = integrate<V>(f, cuts[0], cuts[1], o);
  for (std::size_t i = 1; i + 1 < cuts.size(); ++i) total += integrate<V>(f, cuts[i], cuts[i + 1], o);
  return total;
}

}  // namespace dfcont::numerics
