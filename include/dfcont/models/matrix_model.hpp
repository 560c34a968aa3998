#pragma once
// The generic "matrix model": a vehicle written entirely in a case file, no C++.
//   [matrix]  parameter = V, dofs = y, psi, M/C/K = rows separated by ';', entries by ','
//   [element.NAME]  kind = ..., c = ..., d = ..., b = ..., plus the element's own parameters
// Every entry is a number or an affine expression in the parameter and its inverse,
// e.g. "6e6/V", "-2*3e6", "1e3 + 0.5*V - 2e4/V".
#include <set>
#include <string>

#include "dfcont/io/case_file.hpp"
#include "dfcont/model/model.hpp"

namespace dfcont::models {

// Parses one entry; throws naming `where` and the text on anything but c0 + cp*P + cinv/P.
model::Affine parse_affine(const std::string& text, const std::string& parameter, const std::string& where);

model::Model matrix_model(io::CaseConfig& cfg);

// Every numeric parameter of an element kind must be given in a case file (neutral ones aside).
void require_element_keys(const std::string& kind, const std::set<std::string>& given, const std::string& where);

}  // namespace dfcont::models
