#pragma once
// Fold-augmented problem (LOCA's pattern): the folds of any problem in one of its unknowns,
// continued in a second parameter that the problem holds. Unknowns [x, q]; equations
// F(x; q) = 0 and g(x; q) = 0, g the determinant of dF/dx without the fold unknown's column,
// normalised at a reference point. It is a Problem itself, so the same tracer follows it: the
// forced-response jump boundary in (w, A_R), the hunting fold (nonlinear critical speed) in
// (V, F0y), ...
#include <string>

#include "dfcont/core/continuation.hpp"

namespace dfcont::core {

class FoldProblem : public Problem {
 public:
  // `base` must outlive this and is moved to q at every evaluation; `fold_index` is the unknown
  // in which the base branch folds; `second` one of base.parameters().
  FoldProblem(Problem& base, int fold_index, std::string second, std::string second_unit = "");
  int dim() const override { return m_ + 1; }
  void residual(const VectorXd& x, VectorXd& F) const override;
  // Central differences with a step suited to the determinant row (itself from the Jacobian).
  bool jacobian(const VectorXd& x, MatrixXd& J) const override;
  VectorXd scale() const override { return scale_; }
  std::string invalid(const VectorXd& x) const override;
  Layout layout() const override;
  std::vector<Column> columns() const override;
  void record(const VectorXd& x, std::vector<double>& row) const override;
  int index_second() const { return m_; }
  int fold_index() const { return k_; }
  // Scales from the base problem (its references set by the caller) and |q|; normalises g.
  void set_reference(const VectorXd& x);
  // [x, q] from a fold point of the base problem at the base's current value of q.
  VectorXd start(const VectorXd& base_x) const;

 private:
  bool base_records_second() const;
  MatrixXd base_jacobian(const VectorXd& xb) const;  // analytic, or central differences
  double test(const VectorXd& xb) const;              // determinant without the fold column, unnormalised
  Problem& base_;
  int m_, k_;
  std::string second_, unit_;
  VectorXd scale_;
  double det_scale_ = 1.0;
};

}  // namespace dfcont::core
