#pragma once
// Case files: INI read with Boost.Program_options' config-file parser. Keys are
// "section.key"; --set overrides take "section.key=value" or "key=value" when
// unambiguous. Consumers take the keys they know; finish() rejects the rest, so
// a misspelt key is an error, never silently ignored.
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace dfcont::io {

// "1, 2.5, 3" -> numbers; an empty, non-numeric or non-finite item is an error naming `what`.
std::vector<double> parse_number_list(const std::string& text, const std::string& what);

class CaseConfig {
 public:
  // `path` may be empty (overrides only). Errors name the file, key and value.
  CaseConfig(const std::string& path, const std::vector<std::string>& overrides);
  // A case given as text (the Python module's Case.from_string): `name` stands for the file in
  // messages, `dir` resolves its relative data paths.
  static CaseConfig from_text(const std::string& text, const std::string& name, const std::string& dir,
                              const std::vector<std::string>& overrides);

  const std::string& path() const { return path_; }
  std::string where() const;  // "case file X" or "command line"
  std::string dir() const;    // directory of the case file, for relative data paths

  double num(const std::string& key, std::optional<double> def = std::nullopt);
  int integer(const std::string& key, std::optional<int> def = std::nullopt);
  std::string text(const std::string& key, std::optional<std::string> def = std::nullopt);
  bool flag(const std::string& key, std::optional<bool> def = std::nullopt);
  std::vector<double> list(const std::string& key, std::optional<std::vector<double>> def = std::nullopt);
  // A word from a fixed set; anything else is an error naming the file, key, value and the set.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     std::optional<std::string> def = std::nullopt);
  // Section names starting with prefix, in file order ("element." -> "element.flange", ...).
  std::vector<std::string> sections(const std::string& prefix) const;
  // Takes every key of a section: key -> value.
  std::map<std::string, std::string> take_section(const std::string& section);
  // The same in file order, the keys whole after "section." (a study's [set] wheelset.W).
  std::vector<std::pair<std::string, std::string>> take_section_in_order(const std::string& section);
  // A relation a value must satisfy: throws "<file>: key 'KEY' = VALUE WHAT" when !ok.
  void require(bool ok, const std::string& key, double value, const std::string& what) const;
  // A size whose cost `estimate` (in `units`, e.g. "knot steps") is above `limit` is refused
  // with the estimate, unless the case sets run.force_large = true (the CLI's --force-large).
  void require_affordable(const std::string& key, double value, double estimate, double limit,
                          const std::string& units);
  static constexpr const char* kForceLarge = "run.force_large";
  // Throws if any key of the file or any override was not taken.
  void finish() const;
  // Every key the readers asked for that has a value: given (file or --set) or their default.
  struct KeyUse {
    std::string key, value;
    bool is_default;
  };
  std::vector<KeyUse> uses() const;

 private:
  CaseConfig() = default;
  void parse(std::istream& in);
  void apply_overrides(const std::vector<std::string>& overrides);
  std::optional<std::string> lookup(const std::string& key);
  void defaulted(const std::string& key, const std::string& value);
  std::string path_;
  std::optional<std::string> dir_;  // set for a case given as text
  std::vector<std::string> order_;                 // keys in file order
  // Positions in order_ of each section's keys, for the first order_indexed_ keys: a vehicle
  // case has hundreds of sections and keys, and scanning every key per section was quadratic.
  mutable std::map<std::string, std::vector<std::size_t>, std::less<>> by_section_;
  mutable std::size_t order_indexed_ = 0;
  const std::vector<std::size_t>& keys_of(const std::string& section) const;
  std::map<std::string, std::string> values_;      // file values after full-key overrides
  std::map<std::string, std::string> bare_;        // "key=value" overrides not in the file
  std::map<std::string, std::string> bare_taken_;  // bare key -> full key that took it
  std::set<std::string> taken_;
  std::set<std::string> overridden_;
  std::map<std::string, std::string> defaults_;  // key -> the default its reader used
};

}  // namespace dfcont::io
