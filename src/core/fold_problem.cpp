#include "dfcont/core/fold_problem.hpp"

#include <cmath>

#include "dfcont/error.hpp"
#include "dfcont/numerics/differences.hpp"

namespace dfcont::core {

FoldProblem::FoldProblem(Problem& base, int fold_index, std::vector<std::string> seconds, std::vector<std::string> units)
    : base_(base), m_(base.dim()), k_(fold_index), seconds_(std::move(seconds)), units_(std::move(units)) {
  if (k_ < 0 || k_ >= m_) throw Error("fold problem: the fold unknown is not one of the problem's");
  if (seconds_.empty() || units_.size() != seconds_.size())
    throw Error("fold problem: needs at least one parameter, each with a unit");
  for (std::size_t i = 0; i < seconds_.size(); ++i) {
    base_.parameter(seconds_[i]);  // throws, naming it, when the base cannot vary it
    for (std::size_t j = 0; j < i; ++j)
      if (seconds_[j] == seconds_[i]) throw Error("fold problem: parameter '" + seconds_[i] + "' given twice");
  }
  scale_ = VectorXd::Ones(dim());
}

void FoldProblem::move_base(const VectorXd& x) const {
  for (int i = 0; i < k(); ++i) base_.set_parameter(seconds_[static_cast<std::size_t>(i)], x(m_ + i));
}

MatrixXd FoldProblem::base_jacobian(const VectorXd& xb) const {
  MatrixXd J(m_ - 1, m_);
  if (!base_.jacobian(xb, J)) {
    const VectorXd s = base_.scale();
    numerics::central_jacobian([&](const VectorXd& xx, VectorXd& F) { base_.residual(xx, F); return true; }, xb,
                               [&](Eigen::Index j) { return 1e-6 * s(j); }, J);
  }
  return J;
}

double FoldProblem::test(const VectorXd& xb) const {
  const MatrixXd J = base_jacobian(xb);
  MatrixXd Ju(m_ - 1, m_ - 1);
  for (int j = 0, c = 0; j < m_; ++j)
    if (j != k_) Ju.col(c++) = J.col(j);
  return Ju.determinant();
}

void FoldProblem::residual(const VectorXd& x, VectorXd& F) const {
  move_base(x);
  VectorXd Fb;
  const VectorXd xb = x.head(m_);
  base_.residual(xb, Fb);
  F.resize(m_);
  F.head(m_ - 1) = Fb;
  F(m_ - 1) = test(xb) / det_scale_;
}

// With an analytic base Jacobian: the base rows from it, the column of q and the determinant row
// by central differences with small steps (1e-8 of the scale), since a fold can sit within 1e-6
// (relative) of a kink of an element law (flange contact) and a difference across the kink would
// be meaningless. Without one, the determinant itself comes from differences and is too noisy
// for small steps: the whole system is differenced with steps of 1e-5 of the scale.
bool FoldProblem::jacobian(const VectorXd& x, MatrixXd& J) const {
  const VectorXd xb = x.head(m_);
  move_base(x);
  MatrixXd Jb(m_ - 1, m_);
  if (!base_.jacobian(xb, Jb))
    return numerics::central_jacobian([&](const VectorXd& xx, VectorXd& F) { residual(xx, F); return true; }, x,
                                      [&](Eigen::Index j) { return 1e-5 * scale_(j); }, J);
  J.resize(m_, dim());
  J.topLeftCorner(m_ - 1, m_) = Jb;
  for (int i = 0; i < k(); ++i) {
    const std::string& name = seconds_[static_cast<std::size_t>(i)];
    const double q = x(m_ + i), hq = 1e-6 * scale_(m_ + i);
    VectorXd Fp, Fm;
    base_.set_parameter(name, q + hq);
    base_.residual(xb, Fp);
    const double gp = test(xb);
    base_.set_parameter(name, q - hq);
    base_.residual(xb, Fm);
    const double gm = test(xb);
    J.col(m_ + i).head(m_ - 1) = (Fp - Fm) / (2.0 * hq);
    J(m_ - 1, m_ + i) = (gp - gm) / (2.0 * hq * det_scale_);
    base_.set_parameter(name, q);
  }
  VectorXd xp = xb, xm = xb;
  for (int j = 0; j < m_; ++j) {
    const double h = 1e-8 * scale_(j);
    xp(j) = xb(j) + h;
    xm(j) = xb(j) - h;
    J(m_ - 1, j) = (test(xp) - test(xm)) / (2.0 * h * det_scale_);
    xp(j) = xm(j) = xb(j);
  }
  return true;
}

std::string FoldProblem::invalid(const VectorXd& x) const {
  move_base(x);
  return base_.invalid(x.head(m_));
}

Layout FoldProblem::layout() const {
  Layout l = base_.layout();
  for (std::size_t i = 0; i < seconds_.size(); ++i) l.add(seconds_[i], units_[i]);
  return l;
}

bool FoldProblem::base_records(const std::string& name) const {
  for (const auto& c : base_.columns())
    if (c.name == name) return true;
  return false;
}

// The parameters lead the row, in order, unless the base problem records them already.
std::vector<Column> FoldProblem::columns() const {
  std::vector<Column> lead;
  for (std::size_t i = 0; i < seconds_.size(); ++i)
    if (!base_records(seconds_[i])) lead.push_back({seconds_[i], units_[i]});
  std::vector<Column> c = base_.columns();
  c.insert(c.begin(), lead.begin(), lead.end());
  return c;
}

void FoldProblem::record(const VectorXd& x, std::vector<double>& row) const {
  move_base(x);
  base_.record(x.head(m_), row);
  std::vector<double> lead;
  for (int i = 0; i < k(); ++i)
    if (!base_records(seconds_[static_cast<std::size_t>(i)])) lead.push_back(x(m_ + i));
  row.insert(row.begin(), lead.begin(), lead.end());
}

void FoldProblem::set_reference(const VectorXd& x) {
  move_base(x);
  scale_.head(m_) = base_.scale();
  for (int i = 0; i < k(); ++i) scale_(m_ + i) = std::max(std::fabs(x(m_ + i)), 1e-300);
  // The determinant scales like the product of the Jacobian's column norms: normalising by it
  // keeps the extra equation O(1) like the others.
  const MatrixXd J = base_jacobian(x.head(m_));
  double s = 1.0;
  for (int j = 0; j < m_; ++j)
    if (j != k_) s *= std::max(J.col(j).norm(), 1e-300);
  det_scale_ = s;
}

VectorXd FoldProblem::start(const VectorXd& base_x) const {
  VectorXd x(dim());
  x.head(m_) = base_x;
  for (int i = 0; i < k(); ++i) x(m_ + i) = base_.parameter(seconds_[static_cast<std::size_t>(i)]);
  return x;
}

}  // namespace dfcont::core
