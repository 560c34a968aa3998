#pragma once
// The continuation step keys every analysis section shares: h0, hmin, hmax, tol, max_points.
#include <functional>
#include <optional>
#include <string>

#include "dfcont/core/continuation.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/problems/harmonic_balance.hpp"

namespace dfcont::analysis {

// Reads SECTION.h0, .hmin, .hmax, .tol and .max_points over `defaults`; a value the core would
// refuse (h0 <= 0, hmin > h0 > hmax, tol outside (0, 1e-3), max_points outside [2, 1e6]) is an
// error naming the file, key and value.
core::Options read_steps(io::CaseConfig& cfg, const std::string& section, core::Options defaults);

// SECTION.harmonics (0, the default: the first-harmonic describing-function problem; H >= 1:
// harmonic balance with H harmonics and a bias) and SECTION.samples (AFT samples N; 0: the default
// for the model's laws). Empty when harmonics = 0.
std::optional<problems::HarmonicSetup> read_harmonics(io::CaseConfig& cfg, const std::string& section);
// Progress on stderr after each accepted point of a branch (unless quiet): points so far against
// the point budget of one direction, and where the branch is (`where` of the point's unknowns).
void report_points(core::Options& opt, bool quiet, const std::string& label,
                   std::function<std::string(const core::VectorXd&)> where);
// A DOF given by name or by 0-based index; anything else is an error naming the key and the DOFs.
int read_dof(io::CaseConfig& cfg, const std::string& key, const std::vector<std::string>& dofs, int def);

}  // namespace dfcont::analysis
