#include "dfcont/problems/periodic_orbit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dfcont/error.hpp"

namespace dfcont::problems {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

PeriodicOrbit::PeriodicOrbit(simulation::HybridSystem& sys, ShootingSetup s)
    : sys_(sys), s_(std::move(s)), N_(sys.size()), M_(s_.segments) {
  if (M_ < 1 || M_ > 1000) throw Error("shooting: segments " + std::to_string(M_) + " must be in 1..1000");
  if (s_.autonomous && (s_.section < 0 || s_.section >= N_))
    throw Error("shooting: section state " + std::to_string(s_.section) + " outside the state");
  if (!s_.autonomous && !s_.period_from_parameter && !(s_.period > 0.0))
    throw Error("shooting: a forced orbit needs its period");
  if (static_cast<int>(s_.states.size()) != N_) {
    s_.states.clear();
    for (int i = 0; i < N_; ++i) s_.states.push_back("y" + std::to_string(i));
  }
  state_scale_.assign(static_cast<std::size_t>(N_), 1.0);
  pins_.assign(static_cast<std::size_t>(N_), 0.0);
  sliders_ = sys.slider_states();
}

void PeriodicOrbit::set_pins(const std::vector<double>& y) {
  if (static_cast<int>(y.size()) != N_) throw Error("shooting: one pin value per state expected");
  pins_ = y;
}

// The slider's state came out of every segment bit-for-bit as it went in: it never slid.
bool PeriodicOrbit::still(const VectorXd& x, const std::vector<simulation::Flow>& fl, int i) const {
  for (int m = 0; m < M_; ++m)
    if (fl[static_cast<std::size_t>(m)].y[static_cast<std::size_t>(i)] != segment_start(x, m)[static_cast<std::size_t>(i)])
      return false;
  return true;
}

int PeriodicOrbit::var(int m, int i) const {
  if (!s_.autonomous) return m * N_ + i;
  if (m == 0) return i == s_.section ? -1 : (i < s_.section ? i : i - 1);
  return N_ - 1 + (m - 1) * N_ + i;
}

double PeriodicOrbit::period(const VectorXd& x) const {
  if (s_.autonomous) return x(iT());
  return s_.period_from_parameter ? kTwoPi / x(ip()) : s_.period;
}

std::vector<double> PeriodicOrbit::segment_start(const VectorXd& x, int m) const {
  std::vector<double> y(static_cast<std::size_t>(N_));
  for (int i = 0; i < N_; ++i) {
    const int k = var(m, i);
    y[static_cast<std::size_t>(i)] = k < 0 ? s_.section_value : x(k);
  }
  return y;
}

VectorXd PeriodicOrbit::pack(const std::vector<std::vector<double>>& starts, double T, double p) const {
  if (static_cast<int>(starts.size()) != M_) throw Error("shooting: one start state per segment expected");
  VectorXd x(dim());
  for (int m = 0; m < M_; ++m)
    for (int i = 0; i < N_; ++i)
      if (const int k = var(m, i); k >= 0) x(k) = starts[static_cast<std::size_t>(m)][static_cast<std::size_t>(i)];
  if (s_.autonomous) x(iT()) = T;
  x(ip()) = p;
  return x;
}

void PeriodicOrbit::set_state_scale(const std::vector<double>& sc) {
  if (static_cast<int>(sc.size()) != N_) throw Error("shooting: one scale per state expected");
  state_scale_ = sc;
  for (auto& v : state_scale_) v = v > 0.0 && std::isfinite(v) ? v : 1.0;
}

VectorXd PeriodicOrbit::scale() const {
  VectorXd s(dim());
  for (int m = 0; m < M_; ++m)
    for (int i = 0; i < N_; ++i)
      if (const int k = var(m, i); k >= 0) s(k) = state_scale_[static_cast<std::size_t>(i)];
  if (s_.autonomous) s(iT()) = T_scale_;
  s(ip()) = p_scale_;
  return s;
}

const std::vector<simulation::Flow>& PeriodicOrbit::flows(const VectorXd& x, bool derivatives) const {
  if (cached_x_.size() == x.size() && cached_x_ == x && (cached_derivatives_ || !derivatives)) return cached_;
  const double T = period(x);
  if (!(T > 0.0) || !std::isfinite(T)) throw Error("shooting: period " + fmt(T) + " is not positive");
  sys_.set_continued(x(ip()));
  simulation::FlowOptions o = s_.flow;
  if (!derivatives) o.derivatives = simulation::Derivatives::none;
  // The orbit where derivatives are asked for is a point of the branch: record() will sample it.
  if (derivatives && s_.recorded > 0 && s_.sample_sensitivity_runs) o.samples = record_samples() + 1;
  o.difference_scale = state_scale_;
  std::vector<simulation::Flow> out;
  events_ = grazing_ = 0;
  for (int m = 0; m < M_; ++m) {
    out.push_back(simulation::flow(sys_, m * T / M_, segment_start(x, m), T / M_, o));
    events_ += out.back().events, grazing_ += out.back().grazing;
  }
  cached_ = std::move(out), cached_x_ = x, cached_derivatives_ = derivatives;
  return cached_;
}

void PeriodicOrbit::residual(const VectorXd& x, VectorXd& F) const {
  const auto& fl = flows(x, false);
  F.resize(M_ * N_);
  for (int m = 0; m < M_; ++m) {
    const auto next = segment_start(x, (m + 1) % M_);
    for (int i = 0; i < N_; ++i)
      F(m * N_ + i) = (fl[static_cast<std::size_t>(m)].y[static_cast<std::size_t>(i)] - next[static_cast<std::size_t>(i)]) /
                      state_scale_[static_cast<std::size_t>(i)];
  }
  for (int i : sliders_)
    if (var(0, i) >= 0 && still(x, fl, i))
      F((M_ - 1) * N_ + i) = (segment_start(x, 0)[static_cast<std::size_t>(i)] - pins_[static_cast<std::size_t>(i)]) /
                             state_scale_[static_cast<std::size_t>(i)];
}

// Rows m: d/dy_m = Phi_m, d/dy_{m+1} = -I; the segment's end time t_m + T/M and start time t_m
// move with T: d/dT = f_end (m+1)/M - Phi_m f_start m/M; d/dp = dy/dp (+ the same through T(p)).
bool PeriodicOrbit::jacobian(const VectorXd& x, MatrixXd& J) const {
  const auto& fl = flows(x, true);
  J.setZero(M_ * N_, dim());
  const double p = x(ip());
  const double dTdp = (!s_.autonomous && s_.period_from_parameter) ? -kTwoPi / (p * p) : 0.0;
  for (int m = 0; m < M_; ++m) {
    const auto& f = fl[static_cast<std::size_t>(m)];
    for (int i = 0; i < N_; ++i) {
      if (const int k = var(m, i); k >= 0) J.block(m * N_, k, N_, 1) = f.Phi.col(i);
      if (const int k = var((m + 1) % M_, i); k >= 0) J(m * N_ + i, k) -= 1.0;
    }
    const VectorXd dT = f.f_end * (m + 1.0) / M_ - f.Phi * f.f_start * (static_cast<double>(m) / M_);
    if (s_.autonomous) J.block(m * N_, iT(), N_, 1) = dT;
    J.block(m * N_, ip(), N_, 1) = f.dp + dT * dTdp;
  }
  for (int i : sliders_)
    if (const int k = var(0, i); k >= 0 && still(x, fl, i)) {
      J.row((M_ - 1) * N_ + i).setZero();
      J((M_ - 1) * N_ + i, k) = 1.0;
    }
  for (int i = 0; i < N_; ++i)
    for (int m = 0; m < M_; ++m) J.row(m * N_ + i) /= state_scale_[static_cast<std::size_t>(i)];
  return true;
}

std::string PeriodicOrbit::invalid(const VectorXd& x) const {
  const double T = period(x);
  if (!(T > 0.0)) return "the period " + fmt(T) + " is not positive";
  return {};
}

std::string PeriodicOrbit::unit(int state) const {
  const auto i = static_cast<std::size_t>(state);
  return i < s_.state_units.size() ? s_.state_units[i] : std::string();
}

core::Layout PeriodicOrbit::layout() const {
  core::Layout l;
  for (int m = 0; m < M_; ++m)
    for (int i = 0; i < N_; ++i)
      if (var(m, i) >= 0) l.add(s_.states[static_cast<std::size_t>(i)] + (M_ > 1 ? "@" + std::to_string(m) : ""), unit(i));
  if (s_.autonomous) l.add("period", s_.time_unit);
  l.add(s_.parameter, s_.parameter_unit);
  return l;
}

MatrixXd PeriodicOrbit::monodromy(const VectorXd& x) const {
  const auto& fl = flows(x, true);
  MatrixXd P = MatrixXd::Identity(N_, N_);
  for (const auto& f : fl) P = f.Phi * P;
  return P;
}

std::vector<std::vector<double>> PeriodicOrbit::orbit(const VectorXd& x, int samples) const {
  const double T = period(x);
  const bool cached = cached_x_.size() == x.size() && cached_x_ == x &&
                      cached_.front().samples.size() == static_cast<std::size_t>(samples) + 1;
  sys_.set_continued(x(ip()));
  std::vector<std::vector<double>> out;
  for (int m = 0; m < M_; ++m) {
    auto seg = cached ? cached_[static_cast<std::size_t>(m)].samples
                      : simulation::sample_flow(sys_, m * T / M_, segment_start(x, m), T / M_, samples + 1, s_.flow.integrator);
    seg.pop_back();  // the next segment's start
    out.insert(out.end(), seg.begin(), seg.end());
  }
  return out;
}

std::vector<core::Column> PeriodicOrbit::columns() const {
  std::vector<core::Column> c = {{s_.parameter, s_.parameter_unit}, {"period", s_.time_unit}, {"frequency_hz", "Hz"}};
  for (int i = 0; i < s_.recorded; ++i) c.push_back({"amp_" + s_.states[static_cast<std::size_t>(i)], unit(i)});
  for (int i = 0; i < s_.recorded; ++i) c.push_back({"h1_" + s_.states[static_cast<std::size_t>(i)], unit(i)});
  return c;
}

// Half peak-to-peak from 256 samples a period (relative error below 1e-4 for smooth peaks);
// the first harmonic |2/T int y e^{-jwt}| by the rectangle rule, spectrally accurate on a period.
void PeriodicOrbit::record(const VectorXd& x, std::vector<double>& row) const {
  std::vector<double> key(x.data(), x.data() + x.size());
  if (const auto it = recorded_.find(key); it != recorded_.end()) {
    row = it->second;
    return;
  }
  const double T = period(x);
  row = {x(ip()), T, 1.0 / T};
  if (s_.recorded == 0) return;
  const auto pts = orbit(x, record_samples());
  const std::size_t K = pts.size();
  std::vector<double> h1;
  for (int i = 0; i < s_.recorded; ++i) {
    double lo = pts[0][static_cast<std::size_t>(i)], hi = lo;
    std::complex<double> c = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
      const double v = pts[k][static_cast<std::size_t>(i)];
      lo = std::min(lo, v), hi = std::max(hi, v);
      c += v * std::exp(std::complex<double>(0.0, -kTwoPi * static_cast<double>(k) / static_cast<double>(K)));
    }
    row.push_back(0.5 * (hi - lo));
    h1.push_back(2.0 * std::abs(c) / static_cast<double>(K));
  }
  row.insert(row.end(), h1.begin(), h1.end());
  if (recorded_.size() >= 100000) recorded_.clear();
  recorded_.emplace(std::move(key), row);
}

std::vector<int> PeriodicOrbit::still_sliders(const VectorXd& x) const {
  const auto& fl = flows(x, false);
  std::vector<int> out;
  for (int i : sliders_)
    if (still(x, fl, i)) out.push_back(i);
  return out;
}

core::Spectrum floquet_spectrum(const MatrixXd& monodromy, bool autonomous, const std::vector<int>& neutral) {
  std::vector<int> keep;
  for (int i = 0; i < monodromy.rows(); ++i)
    if (std::find(neutral.begin(), neutral.end(), i) == neutral.end()) keep.push_back(i);
  const MatrixXd P = monodromy(keep, keep);
  Eigen::EigenSolver<MatrixXd> es(P, false);
  std::vector<core::cplx> mu(es.eigenvalues().data(), es.eigenvalues().data() + es.eigenvalues().size());
  double trivial = std::numeric_limits<double>::quiet_NaN();
  if (autonomous && !mu.empty()) {
    auto it = std::min_element(mu.begin(), mu.end(), [](const core::cplx& a, const core::cplx& b) {
      return std::abs(a - 1.0) < std::abs(b - 1.0);
    });
    trivial = std::abs(*it - 1.0);
    mu.erase(it);
  }
  core::Spectrum s = core::multiplier_spectrum(mu);
  double mx = 0.0;
  for (const auto& m : mu) mx = std::max(mx, std::abs(m));
  s.diagnostics = {{"max_multiplier", mx}};
  if (autonomous) s.diagnostics.push_back({"trivial_error", trivial});
  s.diagnostics.push_back({"neutral", static_cast<double>(neutral.size())});
  return s;
}

core::Spectrum Floquet::operator()(const VectorXd& x) const {
  core::Spectrum s = floquet_spectrum(po_.monodromy(x), po_.setup().autonomous, po_.still_sliders(x));
  s.diagnostics.push_back({"grazing", static_cast<double>(po_.grazing_last())});
  return s;
}

std::string classify_multiplier_crossing(const core::Spectrum& s) {
  if (s.values.empty()) return "stability_change";
  const auto it = std::min_element(s.values.begin(), s.values.end(), [](const core::cplx& a, const core::cplx& b) {
    return std::fabs(std::abs(a) - 1.0) < std::fabs(std::abs(b) - 1.0);
  });
  if (std::fabs(std::arg(*it)) > 1e-3) return "neimark_sacker";  // not a real pair split by round-off
  return it->real() > 0.0 ? "fold" : "period_doubling";
}

}  // namespace dfcont::problems
