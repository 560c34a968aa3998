#pragma once
// Every element kind with its parameter schema and factory: the one place the
// CLI, case files and models look elements up.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "dfcont/elements/element.hpp"
#include "dfcont/elements/params.hpp"

namespace dfcont::elements {

struct ElementInfo {
  std::string kind;
  std::string summary;
  std::string seed_ref;
  std::vector<ParamSpec> params;
  std::function<ElementPtr(const std::string& name, const Params&)> make;
};

const std::vector<ElementInfo>& element_catalog();
const ElementInfo& element_info(const std::string& kind);

// Builds an element; `name` identifies it in messages, `given` are parameter texts.
ElementPtr make_element(const std::string& kind, const std::string& name,
                        const std::map<std::string, std::string>& given);

// Resolves a data-file path: an absolute path as given; a relative one against `base_dir` (the
// case file's directory) only, never the working directory first, so a case means the same
// wherever it is run; with no `base_dir` (no case file) relative to the working directory.
std::string resolve_data_path(const std::string& path, const std::string& base_dir = "");

}  // namespace dfcont::elements
