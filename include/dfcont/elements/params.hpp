#pragma once
// Named element parameters with a declared schema: unknown names, non-numbers,
// NaN and out-of-domain values are rejected with the element, name and value.
#include <map>
#include <string>
#include <vector>

namespace dfcont::elements {

enum class Domain { any, positive, nonnegative, text };

struct ParamSpec {
  std::string name;
  std::string default_value;  // empty: required (numbers) or "not given" (text)
  std::string help;
  Domain domain = Domain::any;
};

class Params {
 public:
  Params(std::string owner, const std::vector<ParamSpec>& specs, const std::map<std::string, std::string>& given);
  double num(const std::string& name) const;
  const std::string& text(const std::string& name) const;
  const std::string& owner() const { return owner_; }
  // Error for a value that is valid on its own but violates a relation between parameters.
  [[noreturn]] void fail(const std::string& name, const std::string& why) const;

 private:
  std::string owner_;
  std::map<std::string, std::string> text_;
  std::map<std::string, double> num_;
};

}  // namespace dfcont::elements
