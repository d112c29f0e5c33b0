// pcc_lab core: the data schema reader (config/schema.yaml).
#include "pcc_lab/base/schema.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <mutex>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/base/paths.hpp"


namespace pcc {

const std::vector<SchemaColumn>& DataSchema::table(const std::string& t) const {
  for (const auto& kv : tables)
    if (kv.first == t) return kv.second;
  throw InputError("data schema: no table '" + t + "'");
}

const SchemaColumn& DataSchema::column(const std::string& t, const std::string& name) const {
  for (const auto& c : table(t))
    if (c.name == name) return c;
  throw InputError("data schema: table '" + t + "' has no column '" + name + "'");
}

const SchemaMatrix& DataSchema::matrix(const std::string& name) const {
  std::string known;
  for (const auto& kv : matrices) {
    if (kv.first == name) return kv.second;
    known += (known.empty() ? "" : ", ") + kv.first;
  }
  throw InputError("unknown campaign matrix '" + name + "' (" + known + ")");
}

DataSchema load_schema(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    throw InputError("data schema '" + path + "': " + e.what());
  }
  DataSchema s;
  try {
    for (const auto& t : root["tables"]) {
      std::vector<SchemaColumn> cols;
      for (const auto& c : t.second) {
        SchemaColumn col;
        col.name = c["name"].as<std::string>();
        col.dtype = c["dtype"].as<std::string>();
        col.units = c["units"].as<std::string>();
        col.description = c["description"].as<std::string>();
        col.source = c["source"] ? c["source"].as<std::string>() : "both";
        cols.push_back(col);
      }
      s.tables.emplace_back(t.first.as<std::string>(), cols);
    }
    for (const auto& m : root["matrices"]) {
      SchemaMatrix mx;
      mx.solutions = m.second["solutions"].as<std::vector<std::string>>();
      mx.days = m.second["days"].as<std::vector<double>>();
      if (m.second["betas_deg"]) mx.betas_deg = m.second["betas_deg"].as<std::vector<double>>();
      if (m.second["flaw_layout"]) mx.flaw_layout = m.second["flaw_layout"].as<std::string>();
      mx.default_confinement = m.second["default_confinement"].as<double>();
      for (const auto& c : m.second["conditions"])
        mx.conditions.emplace_back(c["solution"].as<std::string>(), c["days"].as<double>());
      if (m.second["tests"]) mx.tests = m.second["tests"].as<std::vector<std::string>>();
      if (m.second["envelope_confinements"])
        mx.envelope_confinements = m.second["envelope_confinements"].as<std::vector<double>>();
      s.matrices.emplace_back(m.first.as<std::string>(), mx);
    }
  } catch (const YAML::Exception& e) {
    throw InputError("data schema '" + path + "': " + e.what());
  }
  if (s.tables.empty() || s.matrices.empty()) throw InputError("data schema '" + path + "': no tables or matrices");
  return s;
}

const DataSchema& data_schema() {
  static std::once_flag once;
  static DataSchema s;
  std::call_once(once, [] {
    const char* env = std::getenv("PCC_LAB_SCHEMA");
    const std::string found = share_file("config/schema.yaml");
    s = load_schema(env && *env ? std::string(env) : found.empty() ? std::string("config/schema.yaml") : found);
  });
  return s;
}

}  // namespace pcc
