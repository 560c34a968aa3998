#pragma once
// Named parameters and expressions of a case file, evaluated by muParser. A [parameters]
// entry that is a number is a base parameter (settable, continuable); anything else is an
// expression of other parameters, re-evaluated in dependency order whenever a base value
// changes. Expressions are compiled once and bound to one symbol table, so re-evaluating a
// vehicle at another speed costs bytecode evaluations, not parsing.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dfcont/core/parameters.hpp"
#include "dfcont/io/case_file.hpp"

namespace dfcont::models {

// Where each key of a case file stands: "case file X line N" and the text of its comment
// (a parameter's unit); keys set on the command line say so.
class KeyLocator {
 public:
  explicit KeyLocator(const std::string& path);
  std::string where(const std::string& key) const;   // key = "section.key"
  std::string comment(const std::string& key) const;  // "" when none
  std::string where_section(const std::string& section) const;  // "case file X line N: [section]"

 private:
  std::string path_;
  std::map<std::string, std::pair<int, std::string>> lines_;
  std::map<std::string, int> sections_;  // header line of each section
};

class SymbolTable;
struct CompiledExpression;

// One compiled expression over a symbol table.
class Expression {
 public:
  Expression(SymbolTable& table, const std::string& text, const std::string& where);
  ~Expression();
  Expression(const Expression&) = delete;
  Expression& operator=(const Expression&) = delete;
  double value() const;                            // error (naming where) when not finite
  const std::vector<std::string>& uses() const { return uses_; }  // symbols it reads
  const std::vector<double*>& slots() const;  // their value slots in the table, as in uses()
  const std::string& text() const { return text_; }
  const std::string& where() const { return where_; }

 private:
  std::shared_ptr<CompiledExpression> impl_;
  std::string text_, where_;
  std::vector<std::string> uses_;
};

// Every name an expression may read, with stable storage for its value.
class SymbolTable {
 public:
  // Declares a symbol (error on a name muParser cannot read or a duplicate).
  void declare(const std::string& name, const std::string& kind, const std::string& where);
  bool has(const std::string& name) const { return slots_.count(name) > 0; }
  double& slot(const std::string& name);
  const std::string& kind(const std::string& name) const;
  std::string names(const std::string& kind) const;  // "a, b", for messages
  std::string closest(const std::string& name) const;  // nearest declared name ("" if none close)

 private:
  std::map<std::string, double> slots_;
  std::map<std::string, std::string> kinds_;
  std::map<std::string, std::shared_ptr<CompiledExpression>> cache_;  // by text
  friend class Expression;
};

// The [parameters] section: base values, derived expressions in dependency order.
class ParameterTable {
 public:
  // `table` receives every parameter as a symbol. Cycles and unknown names are errors naming
  // the file, line and expression.
  ParameterTable(io::CaseConfig& cfg, const KeyLocator& keys, SymbolTable& table);
  // Base parameters with their units (from the comment's first word) and meaning.
  const core::ParameterSet& base() const { return base_; }
  // Writes the base values into the table and evaluates every derived parameter.
  void evaluate(const core::ParameterSet& values, SymbolTable& table) const;
  int derived_count() const { return static_cast<int>(derived_.size()); }

 private:
  core::ParameterSet base_;
  std::vector<std::pair<std::string, std::unique_ptr<Expression>>> derived_;  // in evaluation order
};

// A linear combination of the symbols of one kind ("dof" or "input"):  coefficients per name
// in `names` order, from the compiled expression evaluated at unit vectors. A constant term,
// a non-linear term or a symbol of another kind is an error naming where.
std::vector<double> combination(const Expression& e, SymbolTable& table, const std::vector<std::string>& dofs,
                                const std::vector<std::string>& inputs, std::vector<double>* input_part);

}  // namespace dfcont::models
