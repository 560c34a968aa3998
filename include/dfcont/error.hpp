#pragma once
// One exception type for every user-facing failure: the message names the
// file / element / key and the offending value, so the CLI can print it as is.
#include <stdexcept>
#include <string>
#include <sstream>

namespace dfcont {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// Not bad input: the analysis found nothing to work on (a DF branch with no point to continue
// from). The CLI exits 1 for it, as for a locus without a limit cycle.
class NothingFound : public Error {
 public:
  explicit NothingFound(const std::string& what) : Error(what) {}
};

// Shortest round-trip text of a number, for messages.
std::string fmt(double v);
// The same with its unit: "0.01 ft" ("0.01" when the unit is empty).
std::string fmt(double v, const std::string& unit);

// Throws unless v is finite: `who` names the owner (element, file, key).
void require_finite(double v, const std::string& who, const std::string& name);

}  // namespace dfcont
