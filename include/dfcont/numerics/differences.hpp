#pragma once
// Central-difference Jacobian of a vector function, one column per unknown with its own step.
// f(x, out) returns false where it cannot be evaluated; then so does the Jacobian.
#include <Eigen/Dense>

namespace dfcont::numerics {

template <class F, class Step>
bool central_jacobian(const F& f, const Eigen::VectorXd& x, const Step& step, Eigen::MatrixXd& J) {
  Eigen::VectorXd xp = x, xm = x, fp, fm;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = step(j);
    xp(j) = x(j) + h;
    xm(j) = x(j) - h;
    if (!f(xp, fp) || !f(xm, fm)) return false;
    if (j == 0) J.resize(fp.size(), x.size());
    J.col(j) = (fp - fm) / (2.0 * h);
    xp(j) = xm(j) = x(j);
  }
  return true;
}

}  // namespace dfcont::numerics
