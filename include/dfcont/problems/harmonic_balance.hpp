#pragma once
// Multi-harmonic balance (seed 3-60..3-66; NLvib's formulation): every DOF as a bias plus H
// harmonics of the fundamental w,
//   q_j(t) = a0_j + sum_k a_kj cos(k w t) + b_kj sin(k w t),
// and the model's equations projected on the same harmonics. Linear terms are exact in the
// harmonic basis; each element's force comes from a pluggable evaluator: alternating
// frequency-time (AFT: samples of the exact law, then the real DFT) for any H, or the element's
// describing functions for H = 1, which makes the DF quasi-linear problems the first member of
// this family. Same model definition as every other method.
//
// Limit cycles: unknowns [Q, w, p], phase condition b_1 = 0 on the reference DOF, so its a_1 is
// the first-harmonic amplitude (the DF's X_r = A, real). Forced response: unknowns [Q, free], the
// free one being w (frequency sweep) or the input amplitude A_R, inputs u_k = Re(A_R s_k e^{jw(t - lag_k)}).
// Q is stored DOF by DOF, each as [a0, a1, b1, ..., aH, bH].
#include <memory>
#include <string>
#include <vector>

#include "dfcont/core/continuation.hpp"
#include "dfcont/model/model.hpp"
#include "dfcont/numerics/fourier.hpp"
#include "dfcont/problems/forced_response.hpp"

namespace dfcont::problems {

using core::MatrixXd;
using core::VectorXd;

// Harmonic coefficients F of an element's force for an input with coefficients Z and velocity
// coefficients V = w D Z. Fz = dF/dZ at fixed V, Fv = dF/dV (used by Hill's method to separate
// stiffness from damping), Fw = dF/dw at fixed Z and V (non-zero only for describing functions,
// whose gains depend on w directly). The total derivative is dF/dZ = Fz + w Fv D.
struct HarmonicForce {
  VectorXd F, Fw;
  MatrixXd Fz, Fv;
};

class ForceEvaluator {
 public:
  virtual ~ForceEvaluator() = default;
  // Fz, Fv and Fw are filled only when `derivatives` is set.
  virtual void evaluate(const VectorXd& Z, const VectorXd& V, double w, bool derivatives, HarmonicForce& out) const = 0;
};

// AFT: memoryless laws sampled pointwise with central-difference slopes; piecewise-linear laws and
// a Coulomb part F0 sgn(zdot) integrated exactly between the located crossings of their kinks
// (of zdot = 0 for Coulomb): smooth in Z, no sampling error;
// the spring-slider (a play operator) as its settled loop, integrated exactly between its located
// stick/slip switches with an exact dF/dZ.
std::unique_ptr<ForceEvaluator> aft_forces(elements::ElementPtr e, const numerics::FourierBasis& basis);
// Whether aft_forces integrates e's law exactly between located switches (piecewise-linear laws
// with their Coulomb parts, the spring-slider): its samples then only have to find them.
bool aft_is_exact(const elements::Element& e);
// H = 1 only: the element's bias+sinusoid describing function (didf; sidf when the bias is zero).
std::unique_ptr<ForceEvaluator> describing_forces(elements::ElementPtr e);

struct HarmonicSetup {
  int harmonics = 1;        // H
  int samples = 0;          // N (AFT); 0: default_samples()
  bool describing = false;  // H = 1 with the elements' describing functions instead of AFT
  // N free of aliasing for polynomial laws ((p + 1) H + 1, even); with laws integrated exactly
  // between located switches (aft_is_exact) at least max(32, 8H); else 512 (error ~10/N^2 for
  // sampled kinks, df-reference.md section 9).
  static int default_samples(const model::Model& m, int H);
  void check() const;
};

class HarmonicBalance : public core::Problem {
 public:
  enum class Kind { limit_cycle, forced };
  // Limit cycles of the autonomous model, phase fixed on DOF `ref`.
  HarmonicBalance(const model::Model& m, int ref, HarmonicSetup s);
  // Forced response: `shape` weights the inputs, `fixed` is the parameter not swept.
  HarmonicBalance(const model::Model& m, VectorXcd shape, Sweep sweep, double fixed, HarmonicSetup s);

  int dim() const override { return n_ * nc_ + (kind_ == Kind::limit_cycle ? 2 : 1); }
  void residual(const VectorXd& x, VectorXd& F) const override;
  bool jacobian(const VectorXd& x, MatrixXd& J) const override;
  VectorXd scale() const override { return scale_; }
  bool rescale(const VectorXd& x, const VectorXd& current, VectorXd& next) const override;
  std::string invalid(const VectorXd& x) const override;
  core::Layout layout() const override;
  // PARAMETER or (omega, frequency_hz, input_amplitude), amplitude (first harmonic of the reference
  // or output DOF), then per DOF: amp_ (first harmonic), phase_deg_, bias_, h2_..hH_ (amplitudes of
  // harmonics 2..H) and peak_ (half peak-to-peak of the synthesised motion); for every contact
  // element (Element::lifted) lift_<element>, the fraction of the period it carries no load.
  std::vector<core::Column> columns() const override;
  // Forced: the parameter not swept ("input_amplitude" or "omega"), for fold curves.
  std::vector<std::string> parameters() const override;
  double parameter(const std::string& name) const override;
  void set_parameter(const std::string& name, double value) override;
  void record(const VectorXd& x, std::vector<double>& row) const override;

  Kind kind() const { return kind_; }
  const HarmonicSetup& setup() const { return setup_; }
  const numerics::FourierBasis& basis() const { return basis_; }
  const model::Model& model() const { return m_; }
  int coefficients() const { return nc_; }
  int iq(int dof, int c) const { return dof * nc_ + c; }
  int iw() const { return n_ * nc_; }  // limit cycle: omega; forced: the free unknown
  int ip() const { return n_ * nc_ + 1; }  // limit cycle only
  int iA() const { return iq(ref_, 1); }   // limit cycle: first-harmonic cosine of the reference DOF
  int ifree() const { return n_ * nc_; }
  double w(const VectorXd& x) const;
  double p(const VectorXd& x) const;
  double AR(const VectorXd& x) const;
  VectorXd Q(const VectorXd& x, int dof) const { return x.segment(dof * nc_, nc_); }
  void set_output(int dof) { ref_ = dof; }
  int ref() const { return ref_; }
  Sweep sweep() const { return sweep_; }

  // A start vector from complex first-harmonic amplitudes (q = Re(X e^{jwt})), higher harmonics zero.
  VectorXd lift(const VectorXcd& X, double w, double p_or_free) const;
  // A point of `from` (same model and kind, other H) in this problem's unknowns: harmonics
  // above the smaller H are dropped or set to zero.
  VectorXd resize(const VectorXd& x, const HarmonicBalance& from) const;
  // Typical magnitudes from a point (scales of unknowns and equations).
  void set_reference(const VectorXd& x);
  // The same problem (kind, reference DOF or input shape, sweep, fixed parameter, N) with H
  // harmonics.
  std::unique_ptr<HarmonicBalance> with_harmonics(int H) const;

  // The model's equations in harmonic coefficients, unscaled (n nc values), with the derivatives
  // when asked: J by Q and w (and A_R for an amplitude sweep); Hill's quadratic pencil
  // lambda^2 M2 + lambda C2 + K2 (K2 = dR/dQ).
  struct Linearisation {
    MatrixXd JQ, M2, C2;
    VectorXd Jw, Jfree;
  };
  void equations(const VectorXd& x, VectorXd& R, Linearisation* lin, bool hill = false) const;

 private:
  const model::Model& m_;
  Kind kind_;
  HarmonicSetup setup_;
  numerics::FourierBasis basis_;
  numerics::FourierBasis fine_;  // 512+ samples per period for the recorded peaks and lift fractions
  int n_, nc_, ref_ = 0;
  VectorXcd shape_;
  Sweep sweep_ = Sweep::frequency;
  double fixed_ = 0.0;
  std::vector<std::unique_ptr<ForceEvaluator>> forces_;
  VectorXd scale_, row_scale_;
  mutable model::Matrices work_;
  mutable double work_p_ = -1.0;
  std::vector<std::size_t> contacts_;  // elements that can lift
  void init();
  VectorXd dof_scales(const VectorXd& x) const;  // typical magnitude of each DOF's coefficients
  // Coefficients of element e's input: Z (all), Zu (the input part) and dZ/dw.
  void element_input(const model::Matrices& mt, std::size_t e, const std::vector<VectorXd>& Qj,
                     const std::vector<VectorXd>& DQ, const std::vector<VectorXd>& U, const std::vector<VectorXd>& dU,
                     double w, VectorXd& Z, VectorXd& Zu, VectorXd& dZw) const;
  const model::Matrices& matrices(double p) const;
  void input_coefficients(const model::Matrices& mats, double w, double AR, std::vector<VectorXd>& U,
                          std::vector<VectorXd>& dUw) const;
};

// Hill's method: the quadratic eigenvalue problem of the linearised periodic system in the
// harmonic basis, its 2n(2H+1) eigenvalues, and the 2n Floquet exponents whose eigenvectors are
// most concentrated on the bias coefficients (the others are copies shifted by multiples of jw).
// Limit cycles drop the trivial exponent (the multiplier closest to 1). Returned as Floquet
// multipliers exp(lambda T), so that they compare directly with shooting.
class HillStability : public core::Stability {
 public:
  explicit HillStability(const HarmonicBalance& hb) : hb_(hb) {}
  std::string name() const override { return "hill"; }
  core::Spectrum operator()(const VectorXd& x) const override;

 private:
  const HarmonicBalance& hb_;
};

// x, a rough point of hb (a DF point lifted: harmonics above the first zero), corrected with the
// harmonics raised one at a time from H = 1, Newton holding unknown `fixed` at each order:
// Newton straight from a DF point fails for H >~ 9 on friction models. Correction::x is in hb's
// unknowns; on failure `why` names the order.
core::Correction raise_harmonics(const HarmonicBalance& hb, const VectorXd& x, int fixed, const core::Options& o);

}  // namespace dfcont::problems
