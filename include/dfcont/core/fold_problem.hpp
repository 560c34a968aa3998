#pragma once
// Fold-augmented problem (LOCA's pattern): the folds of any problem in one of its unknowns,
// moved in further parameters that the problem holds. Unknowns [x, q_1..q_k]; equations
// F(x; q) = 0 and g(x; q) = 0, g the determinant of dF/dx without the fold unknown's column,
// normalised at a reference point. With one q it is a curve the tracer follows (the
// forced-response jump boundary in (w, A_R), the hunting fold in (V, F0y)); with several it is
// the fold surface an optimiser walks (the best nonlinear critical speed over K_psi and K_y).
#include <string>
#include <vector>

#include "dfcont/core/continuation.hpp"

namespace dfcont::core {

class FoldProblem : public Problem {
 public:
  // `base` must outlive this and is moved to q at every evaluation; `fold_index` is the unknown
  // in which the base branch folds; `seconds` some of base.parameters(), `units` theirs.
  FoldProblem(Problem& base, int fold_index, std::vector<std::string> seconds, std::vector<std::string> units);
  FoldProblem(Problem& base, int fold_index, std::string second, std::string second_unit = "")
      : FoldProblem(base, fold_index, std::vector<std::string>{std::move(second)}, {std::move(second_unit)}) {}
  int dim() const override { return m_ + k(); }
  int equations() const override { return m_; }
  void residual(const VectorXd& x, VectorXd& F) const override;
  // Central differences with a step suited to the determinant row (itself from the Jacobian).
  bool jacobian(const VectorXd& x, MatrixXd& J) const override;
  VectorXd scale() const override { return scale_; }
  std::string invalid(const VectorXd& x) const override;
  Layout layout() const override;
  std::vector<Column> columns() const override;
  void record(const VectorXd& x, std::vector<double>& row) const override;
  int k() const { return static_cast<int>(seconds_.size()); }
  int index_second(int i = 0) const { return m_ + i; }
  int fold_index() const { return k_; }
  // Scales from the base problem (its references set by the caller) and |q|; normalises g.
  void set_reference(const VectorXd& x);
  // [x, q] from a fold point of the base problem at the base's current values of q.
  VectorXd start(const VectorXd& base_x) const;

 private:
  void move_base(const VectorXd& x) const;  // the base problem to x's q
  bool base_records(const std::string& name) const;
  MatrixXd base_jacobian(const VectorXd& xb) const;  // analytic, or central differences
  double test(const VectorXd& xb) const;              // determinant without the fold column, unnormalised
  Problem& base_;
  int m_, k_;
  std::vector<std::string> seconds_, units_;
  VectorXd scale_;
  double det_scale_ = 1.0;
};

}  // namespace dfcont::core
