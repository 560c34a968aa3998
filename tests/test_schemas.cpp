// Every JSON output validates against its schema in docs/schemas (named by its "schema" key):
// the record, validation, Monte Carlo and plot outputs of the commands that write them. The
// validator takes the subset of JSON Schema the schemas use (type, enum, required, properties,
// additionalProperties, items, $ref to a sibling file).
#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dfcont::test {

namespace {

json read(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

bool has_type(const json& v, const std::string& t) {
  if (t == "object") return v.is_object();
  if (t == "array") return v.is_array();
  if (t == "string") return v.is_string();
  if (t == "boolean") return v.is_boolean();
  if (t == "null") return v.is_null();
  if (t == "integer") return v.is_number_integer() || (v.is_number_float() && v.get<double>() == std::floor(v.get<double>()));
  if (t == "number") return v.is_number();
  return false;
}

void check(const json& v, const json& s, const fs::path& dir, const std::string& at, std::vector<std::string>& errors) {
  if (s.contains("$ref")) return check(v, read(dir / s["$ref"].get<std::string>()), dir, at, errors);
  if (s.contains("type")) {
    const json types = s["type"].is_array() ? s["type"] : json::array({s["type"]});
    if (std::none_of(types.begin(), types.end(), [&](const json& t) { return has_type(v, t.get<std::string>()); }))
      return errors.push_back(at + ": " + v.dump() + " is not of type " + s["type"].dump());
  }
  if (s.contains("enum") && std::find(s["enum"].begin(), s["enum"].end(), v) == s["enum"].end())
    errors.push_back(at + ": " + v.dump() + " is not one of " + s["enum"].dump());
  if (v.is_object()) {
    for (const auto& k : s.value("required", json::array()))
      if (!v.contains(k.get<std::string>())) errors.push_back(at + ": missing key '" + k.get<std::string>() + "'");
    const json props = s.value("properties", json::object());
    for (const auto& [k, val] : v.items()) {
      if (props.contains(k)) check(val, props[k], dir, at + "." + k, errors);
      else if (s.contains("additionalProperties") && s["additionalProperties"] == false)
        errors.push_back(at + ": key '" + k + "' is not in the schema");
      else if (s.contains("additionalProperties") && s["additionalProperties"].is_object())
        check(val, s["additionalProperties"], dir, at + "." + k, errors);
    }
  }
  if (v.is_array() && s.contains("items"))
    for (std::size_t i = 0; i < v.size(); ++i) check(v[i], s["items"], dir, at + "[" + std::to_string(i) + "]", errors);
}

fs::path schema_dir() { return fs::path(DFCONT_SOURCE_DIR) / "docs" / "schemas"; }

std::vector<std::string> schema_errors(const json& doc) {
  if (!doc.is_object() || !doc.contains("schema") || !doc["schema"].is_string()) return {"no \"schema\" key"};
  const fs::path s = schema_dir() / (doc["schema"].get<std::string>() + ".schema.json");
  if (!fs::exists(s)) return {"no schema file " + s.string()};
  std::vector<std::string> errors;
  check(doc, read(s), schema_dir(), "$", errors);
  return errors;
}

std::string joined(const std::vector<std::string>& e) {
  std::string out;
  for (std::size_t i = 0; i < e.size() && i < 12; ++i) out += "\n  " + e[i];
  return out;
}

std::string cases() { return std::string(DFCONT_SOURCE_DIR) + "/cases/"; }

}  // namespace

int expect_outputs_match_schemas(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") {
      ++n;
      const auto errors = schema_errors(read(e.path()));
      EXPECT_TRUE(errors.empty()) << e.path() << " does not match its schema:" << joined(errors);
    }
  return n;
}

// The validator itself: a summary with a key removed, a wrong type or an unknown key fails.
TEST(Schemas, ValidatorRejectsWhatTheSchemaForbids) {
  const fs::path out = fs::temp_directory_path() / ("dfcont_schema_" + std::to_string(::getpid()));
  fs::remove_all(out);
  ASSERT_EQ(cli("hunting " + cases() + "wheelset_deadband.ini --quiet --out " + out.string()), 0);
  const json good = read(out / "summary.json");
  EXPECT_TRUE(schema_errors(good).empty()) << joined(schema_errors(good));
  json missing = good;
  missing.erase("branches");
  EXPECT_FALSE(schema_errors(missing).empty());
  json typed = good;
  typed["rows"] = "many";
  EXPECT_FALSE(schema_errors(typed).empty());
  json extra = good;
  extra["provenance"]["who"] = "me";
  EXPECT_FALSE(schema_errors(extra).empty());
  json result = good;
  result["results"]["nonlinear_critical_speed"]["value"] = "fast";
  EXPECT_FALSE(schema_errors(result).empty());
  fs::remove_all(out);
}

// The outputs the shipped-plots test does not make (it checks the hunting/forced/random ones).
TEST(Schemas, EveryKindOfOutputMatchesItsSchema) {
  const fs::path base = fs::temp_directory_path() / ("dfcont_schemas_" + std::to_string(::getpid()));
  fs::remove_all(base);
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"shoot", "shoot " + cases() + "rayleigh.ini --max-points 20"},
      {"validate", "validate " + cases() + "rayleigh.ini --points 2"},
      {"validate_random", "validate " + cases() + "random_duffing.ini --set mc_samples=2 --set mc_duration=50"},
      {"ipopt", "hunting " + cases() + "wheelset_deadband.ini --ipopt"},
      {"two_parameter", "hunting " + cases() + "wheelset_deadband.ini --two-parameter F0y --range 200,1000"},
      {"jumps", "forced " + cases() + "duffing_hardening.ini --two-parameter"},
      {"optimize", "optimize " + cases() + "wheelset_deadband.ini --vary 'K_psi=[50000,300000]' --vary 'K_y=[5000,40000]' --constraint 'frequency_hz <= 3'"},
      {"sweep", "random " + cases() + "random_duffing.ini --sweep 0.5,2"},
  };
  for (const auto& [name, args] : runs) {
    std::string err;
    const fs::path out = base / name;
    ASSERT_EQ(cli(args + " --quiet --out " + out.string(), &err), 0) << args << "\n" << err;
    EXPECT_GE(expect_outputs_match_schemas(out), 1) << args;
  }
  std::string err;
  ASSERT_EQ(cli("plot " + (base / "two_parameter").string() + " --quiet --out " + (base / "plot").string(), &err), 0) << err;
  EXPECT_EQ(expect_outputs_match_schemas(base / "plot"), 1);
  fs::remove_all(base);
}

// docs/outputs.md names every schema file, so a reader finds each output's keys.
TEST(Schemas, OutputsDocumentNamesEverySchema) {
  std::ifstream in(fs::path(DFCONT_SOURCE_DIR) / "docs" / "outputs.md");
  std::stringstream ss;
  ss << in.rdbuf();
  int n = 0;
  for (const auto& e : fs::directory_iterator(schema_dir())) {
    ++n;
    EXPECT_NE(ss.str().find("schemas/" + e.path().filename().string()), std::string::npos) << e.path();
  }
  EXPECT_GE(n, 5);
}

}  // namespace dfcont::test
