#pragma once
// A case file read whole: the model, the analysis sections it has ([hunting], [forced],
// [random], [optimize]) and the simulation settings ([simulate], all keys optional). Every key
// is checked: a key no reader takes is an error naming the file.
#include <optional>
#include <string>
#include <vector>

#include "dfcont/analysis/design.hpp"
#include "dfcont/analysis/forced.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/analysis/random.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/simulation/hybrid_ode.hpp"
#include "dfcont/simulation/integrator.hpp"

namespace dfcont::analysis {

struct SimSettings {
  simulation::OdeOptions ode;
  simulation::IntegratorOptions integrator;
  int max_periods = 300;
  double tol = 1e-4;     // per-period amplitude change that counts as settled
  bool floquet = true;
  std::vector<double> ramp_rates;  // parameter units per second, slowest last (hunting)
  double ramp_stop = 0.5;          // hunting has stopped below this fraction of the start amplitude
  int sweep_points = 40;           // stepped frequency sweep (forced)
  std::vector<int> harmonics;      // validate: harmonic-balance orders compared with the exact folds
  double shoot_rtol = 1e-10;       // exact periodic orbits (shoot, validate): CVODES relative tolerance
  int shoot_max_points = 300;      // and their point budget per direction
  bool shoot_adams = false;        // and their method (shoot_method = bdf | adams)
  bool quiet = false;
  // [simulate] keys: rtol, atol, method (bdf | adams), friction (events | regularised), eps,
  // max_periods, tol, floquet, ramp_rates, sweep_points, harmonics, shoot_rtol, shoot_max_points,
  // shoot_method (bdf | adams).
  // Every key has a default.
  static SimSettings read(io::CaseConfig& cfg);
};

struct Case {
  model::Model model;
  std::optional<HuntingOptions> hunting;
  std::optional<ForcedOptions> forced;
  std::optional<RandomOptions> random;
  std::optional<DesignOptions> design;  // [optimize]
  SimSettings sim;
};
Case load_case(const std::string& path, const std::vector<std::string>& overrides = {});
// The case read from an open configuration (its finish() run): load_case's body, for callers
// that also want the configuration's key uses.
Case read_case(io::CaseConfig& cfg);
// The keys a case's model and sections accept that have a value (as given, or the default used),
// with their unit and one line of meaning ("" when not documented), for `dfcont keys`.
struct KeyInfo {
  std::string key, value, unit, meaning;
  bool is_default;
};
std::vector<KeyInfo> case_key_docs(const std::string& path, const std::vector<std::string>& overrides = {});
// Throws "case file PATH: no [SECTION] section (needed by a SECTION analysis)" unless the case
// has that analysis section (hunting, forced or random).
void require_section(const Case& c, const std::string& path, const std::string& section);

}  // namespace dfcont::analysis
