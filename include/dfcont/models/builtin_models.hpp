#pragma once
// Built-in models, each read from its case file ([model] type = ...). Parameter
// names follow the seed's symbols; units are those the case file states.
#include <string>
#include <vector>

#include "dfcont/io/case_file.hpp"
#include "dfcont/model/model.hpp"

namespace dfcont::models {

struct ModelInfo {
  std::string type, summary, seed_ref;
};
const std::vector<ModelInfo>& model_catalog();

// Reads [model] type and the model's own section; throws naming file and key.
model::Model build_model(io::CaseConfig& cfg);

}  // namespace dfcont::models
