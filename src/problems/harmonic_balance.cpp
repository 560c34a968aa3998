#include "dfcont/problems/harmonic_balance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dfcont/error.hpp"

namespace dfcont::problems {

namespace {
constexpr double kPi = std::numbers::pi;
using numerics::FourierBasis;
using Eigen::Index;
}  // namespace

int HarmonicSetup::default_samples(const model::Model& m, int H) {
  int degree = 1;
  bool located = false;  // laws integrated exactly: the samples only have to find the switches
  for (const auto& t : m.elements) {
    if (aft_is_exact(*t.element)) {
      located = true;
      continue;
    }
    const int d = t.element->polynomial_degree();
    if (d < 0) return std::max(512, 8 * (2 * H + 1));
    degree = std::max(degree, d);
  }
  int N = FourierBasis::aliasing_free(H, degree);
  if (located) N = std::max({N, 32, 8 * H});
  return N + (N % 2);
}

void HarmonicSetup::check() const {
  if (harmonics < 1 || harmonics > 200)
    throw Error("harmonics H = " + std::to_string(harmonics) + " must be in [1, 200]");
  if (describing && harmonics != 1)
    throw Error("describing functions give one harmonic: H = " + std::to_string(harmonics) + " needs AFT");
  if (samples != 0 && samples < 2 * harmonics + 1)
    throw Error("samples N = " + std::to_string(samples) + " must be at least 2H + 1 = " + std::to_string(2 * harmonics + 1));
}

namespace {
HarmonicSetup checked(HarmonicSetup s, const model::Model& m) {
  s.check();
  if (s.samples == 0) s.samples = HarmonicSetup::default_samples(m, s.harmonics);
  return s;
}
}  // namespace

HarmonicBalance::HarmonicBalance(const model::Model& m, int ref, HarmonicSetup s)
    : m_(m), kind_(Kind::limit_cycle), setup_(checked(s, m)), basis_(setup_.harmonics, setup_.samples),
      fine_(setup_.harmonics, std::max(512, 2 * setup_.harmonics + 1)), n_(m.n()),
      nc_(basis_.size()), ref_(ref) {
  if (ref < 0 || ref >= n_) throw Error("harmonic balance: reference DOF " + std::to_string(ref) + " is not a DOF of model '" + m.name() + "'");
  init();
}

HarmonicBalance::HarmonicBalance(const model::Model& m, VectorXcd shape, Sweep sweep, double fixed, HarmonicSetup s)
    : m_(m), kind_(Kind::forced), setup_(checked(s, m)), basis_(setup_.harmonics, setup_.samples),
      fine_(setup_.harmonics, std::max(512, 2 * setup_.harmonics + 1)), n_(m.n()),
      nc_(basis_.size()), shape_(std::move(shape)), sweep_(sweep), fixed_(fixed) {
  if (shape_.size() != m.ni())
    throw Error("harmonic balance: " + std::to_string(shape_.size()) + " input weights for " + std::to_string(m.ni()) + " model inputs");
  init();
}

void HarmonicBalance::init() {
  for (std::size_t e = 0; e < m_.elements.size(); ++e) {
    const auto& el = m_.elements[e].element;
    forces_.push_back(setup_.describing ? describing_forces(el) : aft_forces(el, basis_));
    if (el->lifted(-std::numeric_limits<double>::max())) contacts_.push_back(e);
  }
  scale_ = VectorXd::Ones(dim());
  row_scale_ = VectorXd::Ones(n_);
}

double HarmonicBalance::w(const VectorXd& x) const {
  return kind_ == Kind::limit_cycle || sweep_ == Sweep::frequency ? x(iw()) : fixed_;
}
double HarmonicBalance::p(const VectorXd& x) const { return kind_ == Kind::limit_cycle ? x(ip()) : m_.parameter_value(); }
double HarmonicBalance::AR(const VectorXd& x) const {
  if (kind_ == Kind::limit_cycle) return 0.0;
  return sweep_ == Sweep::amplitude ? x(ifree()) : fixed_;
}

const model::Matrices& HarmonicBalance::matrices(double p) const {
  if (p != work_p_) {
    m_.at(p, work_);
    work_p_ = p;
  }
  return work_;
}

void HarmonicBalance::input_coefficients(const model::Matrices& mats, double w, double AR, std::vector<VectorXd>& U,
                                         std::vector<VectorXd>& dUw) const {
  const int ni = kind_ == Kind::forced ? m_.ni() : 0;
  U.assign(static_cast<std::size_t>(ni), VectorXd::Zero(nc_));
  dUw = U;
  for (int k = 0; k < ni; ++k) {
    const cplx u = AR * shape_(k) * std::exp(cplx(0.0, -w * mats.lag(k))), du = u * cplx(0.0, -mats.lag(k));
    U[k](1) = u.real(), U[k](2) = -u.imag();
    dUw[k](1) = du.real(), dUw[k](2) = -du.imag();
  }
}

void HarmonicBalance::equations(const VectorXd& x, VectorXd& R, Linearisation* lin, bool hill) const {
  const double ww = w(x), ar = AR(x);
  const model::Matrices& mt = matrices(p(x));
  const MatrixXd& D = basis_.derivative();
  const int m = n_ * nc_;
  VectorXd d2(nc_);  // d^2/dtheta^2 is diagonal: -k^2
  d2(0) = 0.0;
  for (int k = 1; k <= basis_.harmonics(); ++k) d2(FourierBasis::cos_index(k)) = d2(FourierBasis::sin_index(k)) = -double(k * k);
  std::vector<VectorXd> Qj(n_), DQ(n_);
  for (int j = 0; j < n_; ++j) Qj[j] = Q(x, j), DQ[j] = D * Qj[j];
  R.setZero(m);
  if (lin) {
    lin->JQ.setZero(m, m);
    lin->Jw.setZero(m);
    lin->Jfree.setZero(m);
    if (hill) lin->M2.setZero(m, m), lin->C2.setZero(m, m);
  }
  auto blk = [&](MatrixXd& A, int i, int j) { return A.block(i * nc_, j * nc_, nc_, nc_); };
  const MatrixXd I = hill ? MatrixXd::Identity(nc_, nc_) : MatrixXd();
  // Linear part: (K + w C D + w^2 M D^2) Q.
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) {
      const double k = mt.K(i, j), c = mt.C(i, j), ms = mt.M(i, j);
      if (k == 0.0 && c == 0.0 && ms == 0.0) continue;
      R.segment(i * nc_, nc_) += k * Qj[j] + ww * c * DQ[j] + ww * ww * ms * d2.cwiseProduct(Qj[j]);
      if (!lin) continue;
      auto b = blk(lin->JQ, i, j);
      b.diagonal() += VectorXd::Constant(nc_, k) + ww * ww * ms * d2;
      b += ww * c * D;
      lin->Jw.segment(i * nc_, nc_) += c * DQ[j] + 2.0 * ww * ms * d2.cwiseProduct(Qj[j]);
      if (hill) blk(lin->M2, i, j) = ms * I, blk(lin->C2, i, j) = c * I + 2.0 * ww * ms * D;
    }
  // Inputs: (Bu + w Bd D) U.
  std::vector<VectorXd> U, dU;
  input_coefficients(mt, ww, ar, U, dU);
  for (int i = 0; i < n_; ++i)
    for (std::size_t k = 0; k < U.size(); ++k) {
      const double bu = mt.Bu(i, static_cast<Index>(k)), bd = mt.Bd(i, static_cast<Index>(k));
      if (bu == 0.0 && bd == 0.0) continue;
      const VectorXd DU = D * U[k];
      R.segment(i * nc_, nc_) -= bu * U[k] + ww * bd * DU;
      if (!lin) continue;
      lin->Jw.segment(i * nc_, nc_) -= bu * dU[k] + bd * DU + ww * bd * (D * dU[k]);
      if (sweep_ == Sweep::amplitude) lin->Jfree.segment(i * nc_, nc_) -= (bu * U[k] + ww * bd * DU) / ar;
    }
  // Elements: z = (c + w d D) Q + (g + w gd D) U, forces entering along b.
  HarmonicForce hf;
  for (std::size_t e = 0; e < forces_.size(); ++e) {
    VectorXd Z, Zu, dZw;
    element_input(mt, e, Qj, DQ, U, dU, ww, Z, Zu, dZw);
    const VectorXd DZ = D * Z;
    forces_[e]->evaluate(Z, ww * DZ, ww, lin != nullptr, hf);
    const VectorXd& be = mt.b[e];
    for (int i = 0; i < n_; ++i)
      if (be(i) != 0.0) R.segment(i * nc_, nc_) += be(i) * hf.F;
    if (!lin) continue;
    // Velocity parts only for rate-dependent laws (Fv is zero otherwise: skip its products).
    const bool rate = !hf.Fv.isZero(0.0);
    const MatrixXd JZ = rate ? MatrixXd(hf.Fz + ww * hf.Fv * D) : hf.Fz;
    const VectorXd dFw = rate ? VectorXd(hf.Fw + hf.Fv * DZ + JZ * dZw) : VectorXd(hf.Fw + JZ * dZw);
    const MatrixXd JZD = mt.d[e].isZero(0.0) ? MatrixXd() : MatrixXd(JZ * D);
    for (int i = 0; i < n_; ++i) {
      if (be(i) == 0.0) continue;
      lin->Jw.segment(i * nc_, nc_) += be(i) * dFw;
      if (sweep_ == Sweep::amplitude && ar != 0.0) lin->Jfree.segment(i * nc_, nc_) += be(i) * (JZ * Zu) / ar;
      for (int j = 0; j < n_; ++j) {
        const double c = mt.c[e](j), d = mt.d[e](j);
        if (c == 0.0 && d == 0.0) continue;
        if (c != 0.0) blk(lin->JQ, i, j) += (be(i) * c) * JZ;
        if (d != 0.0) blk(lin->JQ, i, j) += (be(i) * ww * d) * JZD;
        if (!hill) continue;
        // Hill: y = e^{lambda t} p(t) gives lambda (Fz d + Fv (c + 2 w d D)) and lambda^2 Fv d.
        if (d != 0.0) blk(lin->C2, i, j) += (be(i) * d) * hf.Fz;
        if (!rate) continue;
        blk(lin->C2, i, j) += be(i) * (hf.Fv * (c * I + 2.0 * ww * d * D));
        if (d != 0.0) blk(lin->M2, i, j) += be(i) * d * hf.Fv;
      }
    }
  }
}

void HarmonicBalance::element_input(const model::Matrices& mt, std::size_t e, const std::vector<VectorXd>& Qj,
                                    const std::vector<VectorXd>& DQ, const std::vector<VectorXd>& U,
                                    const std::vector<VectorXd>& dU, double ww, VectorXd& Z, VectorXd& Zu,
                                    VectorXd& dZw) const {
  const MatrixXd& D = basis_.derivative();
  Z.setZero(nc_), dZw.setZero(nc_), Zu.setZero(nc_);
  for (int j = 0; j < n_; ++j) {
    const double c = mt.c[e](j), d = mt.d[e](j);
    if (c != 0.0) Z += c * Qj[j];
    if (d != 0.0) Z += ww * d * DQ[j], dZw += d * DQ[j];
  }
  if (!mt.g.empty() && mt.g[e].size() > 0)
    for (std::size_t k = 0; k < U.size(); ++k) {
      const double g = mt.g[e](static_cast<Index>(k)), gd = mt.gd[e].size() ? mt.gd[e](static_cast<Index>(k)) : 0.0;
      if (g == 0.0 && gd == 0.0) continue;
      const VectorXd DU = D * U[k];
      Zu += g * U[k] + ww * gd * DU;
      dZw += g * dU[k] + gd * DU + ww * gd * (D * dU[k]);
    }
  Z += Zu;
}

void HarmonicBalance::residual(const VectorXd& x, VectorXd& F) const {
  VectorXd R;
  equations(x, R, nullptr);
  const int m = n_ * nc_;
  F.resize(dim() - 1);
  for (int i = 0; i < n_; ++i) F.segment(i * nc_, nc_) = R.segment(i * nc_, nc_) / row_scale_(i);
  if (kind_ == Kind::limit_cycle) F(m) = x(iq(ref_, 2)) / scale_(iq(ref_, 1));
}

bool HarmonicBalance::jacobian(const VectorXd& x, MatrixXd& J) const {
  VectorXd R;
  Linearisation lin;
  equations(x, R, &lin);
  const int m = n_ * nc_;
  J.setZero(dim() - 1, dim());
  J.block(0, 0, m, m) = lin.JQ;
  if (kind_ == Kind::limit_cycle) {
    J.col(iw()).head(m) = lin.Jw;
    // The parameter column by central differences: the model's entries are affine in p and 1/p,
    // so the truncation error is far below the residual tolerance.
    const double pp = x(ip()), h = 1e-6 * std::max(std::fabs(pp), 1e-3);
    VectorXd xp = x, Rp, Rm;
    xp(ip()) = pp + h;
    equations(xp, Rp, nullptr);
    xp(ip()) = pp - h;
    equations(xp, Rm, nullptr);
    J.col(ip()).head(m) = (Rp - Rm) / (2.0 * h);
    J(m, iq(ref_, 2)) = 1.0 / scale_(iq(ref_, 1));
  } else {
    J.col(ifree()).head(m) = sweep_ == Sweep::frequency ? lin.Jw : lin.Jfree;
  }
  for (int i = 0; i < n_; ++i) J.middleRows(i * nc_, nc_) /= row_scale_(i);
  return true;
}

VectorXd HarmonicBalance::lift(const VectorXcd& X, double ww, double val) const {
  VectorXcd Y = X;
  if (kind_ == Kind::limit_cycle && std::abs(X(ref_)) > 0.0) Y *= std::conj(X(ref_)) / std::abs(X(ref_));
  VectorXd x = VectorXd::Zero(dim());
  for (int j = 0; j < n_; ++j) x(iq(j, 1)) = Y(j).real(), x(iq(j, 2)) = -Y(j).imag();
  if (kind_ == Kind::limit_cycle) {
    x(iq(ref_, 2)) = 0.0;
    x(iw()) = ww, x(ip()) = val;
  } else {
    x(ifree()) = val;
  }
  return x;
}

std::unique_ptr<HarmonicBalance> HarmonicBalance::with_harmonics(int H) const {
  HarmonicSetup s = setup_;
  s.harmonics = H;
  auto hb = kind_ == Kind::limit_cycle ? std::make_unique<HarmonicBalance>(m_, ref_, s)
                                       : std::make_unique<HarmonicBalance>(m_, shape_, sweep_, fixed_, s);
  hb->ref_ = ref_;
  return hb;
}

namespace {
// Unknown `i` of `from` (a coefficient of a DOF, or one after them: omega, the parameter) in
// `to`, the same problem with other H.
int same_unknown(int i, const HarmonicBalance& from, const HarmonicBalance& to) {
  const int n = from.model().n(), nc = from.coefficients();
  if (i >= n * nc) return n * to.coefficients() + (i - n * nc);
  if (i % nc >= to.coefficients()) throw Error("harmonic balance: a harmonic above H = 1 cannot be held while raising H");
  return to.iq(i / nc, i % nc);
}
}  // namespace

core::Correction raise_harmonics(const HarmonicBalance& hb, const VectorXd& x, int fixed, const core::Options& o) {
  std::unique_ptr<HarmonicBalance> low = hb.with_harmonics(1);
  core::Correction c;
  c.x = low->resize(x, hb);
  for (int h = 1; h <= hb.basis().harmonics(); ++h) {
    auto next = hb.with_harmonics(h);
    const VectorXd guess = next->resize(c.x, *low);
    next->set_reference(guess);
    c = core::correct(*next, guess, same_unknown(fixed, hb, *next), o);
    if (!c.ok) {
      c.why = "Newton failed at H = " + std::to_string(h) + (c.why.empty() ? "" : ": " + c.why);
      return c;
    }
    low = std::move(next);
  }
  return c;
}

VectorXd HarmonicBalance::resize(const VectorXd& x, const HarmonicBalance& from) const {
  VectorXd y = VectorXd::Zero(dim());
  const int k = std::min(nc_, from.nc_);
  for (int j = 0; j < n_; ++j) y.segment(j * nc_, k) = x.segment(j * from.nc_, k);
  y.tail(dim() - n_ * nc_) = x.tail(from.dim() - n_ * from.nc_);
  return y;
}

namespace {
double dof_size(const VectorXd& q) { return q.cwiseAbs().maxCoeff(); }
// Floor of a DOF's scale relative to the largest DOF: a DOF that is zero by symmetry (bounce under
// pure roll input) must not turn round-off into scaled Newton steps above the step tolerance.
constexpr double kScaleFloor = 1e-4;
}  // namespace

VectorXd HarmonicBalance::dof_scales(const VectorXd& x) const {
  double all = 1e-300;
  VectorXd s(n_);
  for (int j = 0; j < n_; ++j) s(j) = dof_size(Q(x, j)), all = std::max(all, s(j));
  // A DOF at rest by symmetry (bounce under pure roll input) is measured against the element
  // inputs it shares with the moving DOFs, in its own units: when it starts to move (wheel lift)
  // the scaled unknowns then stay of order one.
  const model::Matrices& mt = matrices(p(x));
  VectorXd floor = VectorXd::Constant(n_, kScaleFloor * all);
  for (std::size_t e = 0; e < m_.elements.size(); ++e)
    for (int j = 0; j < n_; ++j) {
      if (mt.c[e](j) == 0.0) continue;
      double z = 0.0;
      for (int k = 0; k < n_; ++k)
        if (k != j) z += std::fabs(mt.c[e](k)) * s(k);
      floor(j) = std::max(floor(j), 0.1 * z / std::fabs(mt.c[e](j)));
    }
  return s.cwiseMax(floor);
}

void HarmonicBalance::set_reference(const VectorXd& x) {
  const VectorXd s = dof_scales(x);
  for (int j = 0; j < n_; ++j) scale_.segment(j * nc_, nc_).setConstant(s(j));
  scale_(iw()) = std::max(std::fabs(x(iw())), 1e-300);
  if (kind_ == Kind::limit_cycle) scale_(ip()) = std::max(std::fabs(x(ip())), 1e-300);
  const model::Matrices& mt = matrices(p(x));
  const double ww = w(x);
  double forcing = 0.0;
  if (kind_ == Kind::forced)
    forcing = (mt.Bu.cwiseAbs() + ww * mt.Bd.cwiseAbs()).sum() * AR(x) * shape_.cwiseAbs().maxCoeff();
  // Equations in units of the forces acting: linear terms, forcing, and each element's force at
  // its small-amplitude gain (all of a DOF's stiffness may sit in elements: contacts, flanges).
  const double ar = AR(x), shape_max = kind_ == Kind::forced ? shape_.cwiseAbs().maxCoeff() : 0.0;
  for (int i = 0; i < n_; ++i) {
    double r = forcing;
    for (int j = 0; j < n_; ++j)
      r += (std::fabs(mt.K(i, j)) + ww * std::fabs(mt.C(i, j)) + ww * ww * std::fabs(mt.M(i, j))) * s(j);
    for (std::size_t e = 0; e < m_.elements.size(); ++e) {
      if (mt.b[e](i) == 0.0) continue;
      double z = 0.0;
      for (int j = 0; j < n_; ++j) z += (std::fabs(mt.c[e](j)) + ww * std::fabs(mt.d[e](j))) * s(j);
      if (!mt.g.empty() && mt.g[e].size() > 0)
        for (Index k = 0; k < mt.g[e].size(); ++k)
          z += (std::fabs(mt.g[e](k)) + (mt.gd[e].size() ? ww * std::fabs(mt.gd[e](k)) : 0.0)) * ar * shape_max;
      r += std::fabs(mt.b[e](i)) * std::fabs(m_.elements[e].element->linear_gain()) * z;
    }
    row_scale_(i) = r > 0.0 ? r : 1.0;
  }
}

bool HarmonicBalance::rescale(const VectorXd& x, const VectorXd& current, VectorXd& next) const {
  if (kind_ != Kind::forced) return false;
  const VectorXd sc = dof_scales(x);
  next = current;
  bool changed = false;
  for (int j = 0; j < n_; ++j) {
    const double s = sc(j), c = current(j * nc_);
    if (s > 2.0 * c || s < 0.5 * c) changed = true;
    next.segment(j * nc_, nc_).setConstant(s);
  }
  return changed;
}

std::string HarmonicBalance::invalid(const VectorXd& x) const {
  if (!(w(x) > 0.0)) return "frequency reached zero";
  if (kind_ == Kind::limit_cycle && !(x(iA()) > 0.0)) return "amplitude reached zero";
  if (kind_ == Kind::forced && !(AR(x) > 0.0)) return "input amplitude reached zero";
  return {};
}

core::Layout HarmonicBalance::layout() const {
  core::Layout l;
  for (int j = 0; j < n_; ++j) {
    const std::string& d = m_.dofs()[static_cast<std::size_t>(j)];
    const std::string& u = m_.dof_unit(j);
    l.add("a0_" + d, u);
    for (int k = 1; k <= basis_.harmonics(); ++k) {
      l.add("a" + std::to_string(k) + "_" + d, u);
      l.add("b" + std::to_string(k) + "_" + d, u);
    }
  }
  if (kind_ == Kind::limit_cycle) {
    l.add("omega", "rad/s");
    l.add(m_.parameter(), m_.parameters().has(m_.parameter()) ? m_.parameters().at(m_.parameter()).unit : "");
  } else {
    l.add(sweep_ == Sweep::frequency ? "omega" : "input_amplitude", sweep_ == Sweep::frequency ? "rad/s" : m_.input_unit());
  }
  return l;
}

std::vector<core::Column> HarmonicBalance::columns() const {
  std::vector<core::Column> c;
  const std::string& ua = m_.dof_unit(ref_);
  if (kind_ == Kind::limit_cycle)
    c = {{m_.parameter(), layout()[ip()].unit}, {"amplitude", ua}, {"frequency_hz", "Hz"}, {"omega", "rad/s"}};
  else
    c = {{"omega", "rad/s"}, {"frequency_hz", "Hz"}, {"input_amplitude", m_.input_unit()}, {"amplitude", ua}};
  for (int j = 0; j < n_; ++j) {
    const std::string& d = m_.dofs()[static_cast<std::size_t>(j)];
    const std::string& u = m_.dof_unit(j);
    c.push_back({"amp_" + d, u});
    c.push_back({"phase_deg_" + d, "deg"});
    c.push_back({"bias_" + d, u});
    for (int k = 2; k <= basis_.harmonics(); ++k) c.push_back({"h" + std::to_string(k) + "_" + d, u});
    c.push_back({"peak_" + d, u});
  }
  for (std::size_t e : contacts_) c.push_back({"lift_" + m_.elements[e].element->name(), ""});
  return c;
}

void HarmonicBalance::record(const VectorXd& x, std::vector<double>& row) const {
  auto amp = [&](int j, int k) { return std::hypot(x(iq(j, 2 * k - 1)), x(iq(j, 2 * k))); };
  const double ww = w(x);
  if (kind_ == Kind::limit_cycle) row = {x(ip()), amp(ref_, 1), ww / (2.0 * kPi), ww};
  else row = {ww, ww / (2.0 * kPi), AR(x), amp(ref_, 1)};
  const numerics::FourierBasis& fine = fine_;
  for (int j = 0; j < n_; ++j) {
    row.push_back(amp(j, 1));
    row.push_back(std::atan2(-x(iq(j, 2)), x(iq(j, 1))) * 180.0 / kPi);
    row.push_back(x(iq(j, 0)));
    for (int k = 2; k <= basis_.harmonics(); ++k) row.push_back(amp(j, k));
    const VectorXd q = fine.synthesis() * Q(x, j);
    row.push_back(0.5 * (q.maxCoeff() - q.minCoeff()));
  }
  if (contacts_.empty()) return;
  const model::Matrices& mt = matrices(p(x));
  std::vector<VectorXd> Qj(n_), DQ(n_), U, dU;
  for (int j = 0; j < n_; ++j) Qj[j] = Q(x, j), DQ[j] = basis_.derivative() * Qj[j];
  input_coefficients(mt, ww, AR(x), U, dU);
  for (std::size_t e : contacts_) {
    VectorXd Z, Zu, dZw;
    element_input(mt, e, Qj, DQ, U, dU, ww, Z, Zu, dZw);
    const VectorXd z = fine.synthesis() * Z;
    int lifted = 0;
    for (int i = 0; i < z.size(); ++i) lifted += m_.elements[e].element->lifted(z(i));
    row.push_back(double(lifted) / double(z.size()));
  }
}

std::vector<std::string> HarmonicBalance::parameters() const {
  if (kind_ != Kind::forced) return {};
  return {sweep_ == Sweep::frequency ? "input_amplitude" : "omega"};
}

double HarmonicBalance::parameter(const std::string& name) const {
  const auto names = parameters();
  if (names.empty() || name != names.front())
    throw Error("harmonic balance: no fixed parameter '" + name + "'" + (names.empty() ? "" : " (it has " + names.front() + ")"));
  return fixed_;
}

void HarmonicBalance::set_parameter(const std::string& name, double value) {
  parameter(name);
  fixed_ = value;
}

core::Spectrum HillStability::operator()(const VectorXd& x) const {
  VectorXd R;
  HarmonicBalance::Linearisation lin;
  hb_.equations(x, R, &lin, true);
  const int m = static_cast<int>(lin.JQ.rows()), n = hb_.model().n(), nc = hb_.coefficients(), H = hb_.basis().harmonics();
  // First-order companion form of lambda^2 M2 + lambda C2 + K2.
  Eigen::PartialPivLU<MatrixXd> lu(lin.M2);
  MatrixXd A = MatrixXd::Zero(2 * m, 2 * m);
  A.topRightCorner(m, m).setIdentity();
  A.bottomLeftCorner(m, m) = -lu.solve(lin.JQ);
  A.bottomRightCorner(m, m) = -lu.solve(lin.C2);
  Eigen::EigenSolver<MatrixXd> es(A);
  if (es.info() != Eigen::Success) throw Error("hill: the eigenvalue problem did not converge");
  // Centroid of each eigenvector over the complex harmonic index -H..H: the physical exponents
  // are the copies centred on harmonic 0.
  struct Cand {
    cplx lambda;
    double centroid;
  };
  std::vector<Cand> all;
  for (int i = 0; i < 2 * m; ++i) {
    const Eigen::VectorXcd v = es.eigenvectors().col(i).head(m);
    double num = 0.0, den = 0.0;
    for (int j = 0; j < n; ++j) {
      den += std::norm(v(j * nc));
      for (int k = 1; k <= H; ++k) {
        const cplx a = v(j * nc + 2 * k - 1), b = v(j * nc + 2 * k);
        const double up = std::norm(0.5 * (a - cplx(0, 1) * b)), down = std::norm(0.5 * (a + cplx(0, 1) * b));
        num += k * (up - down), den += up + down;
      }
    }
    all.push_back({es.eigenvalues()(i), den > 0.0 ? num / den : 0.0});
  }
  std::sort(all.begin(), all.end(), [](const Cand& a, const Cand& b) { return std::fabs(a.centroid) < std::fabs(b.centroid); });
  all.resize(static_cast<std::size_t>(2 * n));
  const double T = 2.0 * kPi / hb_.w(x);
  std::vector<cplx> mu;
  double worst = 0.0;
  for (const auto& c : all) mu.push_back(std::exp(c.lambda * T)), worst = std::max(worst, std::fabs(c.centroid));
  double trivial_error = 0.0;
  if (hb_.kind() == HarmonicBalance::Kind::limit_cycle) {
    auto it = std::min_element(mu.begin(), mu.end(), [](cplx a, cplx b) { return std::abs(a - 1.0) < std::abs(b - 1.0); });
    trivial_error = std::abs(*it - 1.0);
    mu.erase(it);
  }
  core::Spectrum s = core::multiplier_spectrum(mu);
  s.diagnostics = {{"max_centroid", worst}};
  if (hb_.kind() == HarmonicBalance::Kind::limit_cycle) s.diagnostics.push_back({"trivial_error", trivial_error});
  return s;
}

}  // namespace dfcont::problems
