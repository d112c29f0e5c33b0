// pcc_lab core: the data schema (config/schema.yaml), read once: the HDF5 tables' columns (names, units,
// descriptions) and the campaign matrices. The Python side reads the same file (src/pcc_lab/schema.py).
#pragma once
#include <string>
#include <vector>

namespace pcc {

struct SchemaColumn {
  std::string name, dtype, units, description, source;  ///< source: "both" or "logger"
};

struct SchemaMatrix {
  std::vector<std::string> solutions;
  std::vector<double> days;       ///< [d]; air runs at 0
  std::vector<double> betas_deg;  ///< flawed matrices only
  std::string flaw_layout;        ///< prefix of the layout name (+ beta), flawed matrices only
  double default_confinement = 0; ///< [Pa]
  /// characterisation matrices: the (solution, days) conditions (instead of solutions x days), the test
  /// types run for each, and the triaxial confinements of the envelope [Pa] (with the ucs at 0)
  std::vector<std::pair<std::string, double>> conditions;
  std::vector<std::string> tests;
  std::vector<double> envelope_confinements;
};

struct DataSchema {
  /// The columns of table `table` (stress_strain, cracks); throws if the table is unknown.
  const std::vector<SchemaColumn>& table(const std::string& table) const;
  /// One column; throws if unknown.
  const SchemaColumn& column(const std::string& table, const std::string& name) const;
  /// A campaign matrix (table1, table7); throws InputError naming the known ones.
  const SchemaMatrix& matrix(const std::string& name) const;
  std::vector<std::pair<std::string, std::vector<SchemaColumn>>> tables;
  std::vector<std::pair<std::string, SchemaMatrix>> matrices;
};

/// The schema of this installation (config/schema.yaml, or $PCC_LAB_SCHEMA), loaded on first use.
const DataSchema& data_schema();
/// Parse a schema file (tests).
DataSchema load_schema(const std::string& path);

}  // namespace pcc
