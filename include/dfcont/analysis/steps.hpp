#pragma once
// The continuation step keys every analysis section shares: h0, hmin, hmax, tol, max_points.
#include <string>

#include "dfcont/core/continuation.hpp"
#include "dfcont/io/case_file.hpp"

namespace dfcont::analysis {

// Reads SECTION.h0, .hmin, .hmax, .tol and .max_points over `defaults`; a value the core would
// refuse (h0 <= 0, hmin > h0 > hmax, tol outside (0, 1e-3), max_points outside [2, 1e6]) is an
// error naming the file, key and value.
core::Options read_steps(io::CaseConfig& cfg, const std::string& section, core::Options defaults);

}  // namespace dfcont::analysis
