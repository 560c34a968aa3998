#pragma once
// Exact periodic orbits of a model's hybrid ODE (the equations `simulate` integrates) traced by
// shooting and pseudo-arclength continuation, started from a point of a DF branch: hunting
// (autonomous, continued in the model parameter) and forced response (continued in the forcing
// frequency or amplitude). Floquet multipliers at every point; folds, period doublings and
// Neimark-Sacker points located by the core's monitors. No I/O here.
#include <memory>
#include <optional>
#include <string>

#include "dfcont/analysis/forced.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/core/branch_record.hpp"
#include "dfcont/problems/periodic_orbit.hpp"
#include "dfcont/simulation/hybrid_ode.hpp"

namespace dfcont::analysis {

struct ShootOptions {
  int segments = 1;
  simulation::Derivatives derivatives = simulation::Derivatives::sensitivities;
  double rtol = 1e-10, atol = 1e-13;
  // CVODES's Adams method instead of BDF: about half the cost on the Table 2-1 wheelset, where
  // the contact springs are not stiff enough to need BDF.
  bool adams = false;
  // Arclength steps in scaled unknowns, residual tolerance (relative to each state's size).
  core::Options steps = core::Options::steps(0.05, 0.4, 1e-8, 300);
  bool quiet = false;
};

// A model's exact periodic-orbit problem, ready for continuation or single corrections.
struct Shooter {
  Shooter(const model::Model& m, const ShootOptions& o, const simulation::Input* forcing,
          simulation::HybridOde::Continued continued);
  simulation::HybridOde ode;
  std::unique_ptr<problems::PeriodicOrbit> orbit;
  std::unique_ptr<problems::Floquet> floquet;
  // Unknowns of the orbit from a DF solution X at frequency w (DF convention q = Re(X e^{jwt})),
  // with the state scales set from that harmonic guess. Autonomous: phase shifted so that the
  // reference DOF crosses its section value rising.
  core::VectorXd from_harmonic(const model::VectorXcd& X, double w, double p);
  // Unknowns of the orbit a forward run settles on: from y0 at parameter p, `periods` periods of
  // about T are integrated, then the next two rising crossings of the section give the start
  // state and the period. nullopt when the run does not cross the section twice.
  std::optional<core::VectorXd> from_simulation(const std::vector<double>& y0, double T, double p, int periods);
  // Newton at the fixed parameter from x0; nullopt when it does not converge (why, if given, says
  // what stopped it).
  std::optional<core::VectorXd> correct(const core::VectorXd& x0, std::string* why = nullptr) const;
  core::Options options;
};

// The exact hunting branch from a point of a DF hunting record (the stable DF point nearest
// above the DF fold, else the DF start): traced both ways within [p_min, p_max] and reference
// amplitudes [A_min or 1e-3 A_max, A_max]. Columns: PARAMETER, period, frequency_hz, amp_ and h1_
// per DOF (half peak-to-peak, first harmonic), amplitude (= amp_ of the reference DOF); Floquet
// spectrum per row (max_multiplier, trivial_error). Results: exact_critical_speed (lowest
// parameter on the branch, a fold when labelled so), start point, method.
core::BranchRecord shoot_hunting(const model::Model& m, const HuntingOptions& ho, const core::BranchRecord& df,
                                 const ShootOptions& o);

// The exact forced branch of each DF branch's fixed value, from its DF start point.
core::BranchRecord shoot_forced(const model::Model& m, const ForcedOptions& fo, const core::BranchRecord& df,
                                const ShootOptions& o);

}  // namespace dfcont::analysis
