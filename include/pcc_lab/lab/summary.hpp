// pcc_lab lab layer: the summary of a test as JSON, the keys the CLI prints and the ROS lab publishes
// (README, "Result keys"). Stresses in MPa and moduli in GPa here only: these are human-facing.
#pragma once
#include <nlohmann/json.hpp>
#include <vector>

#include "pcc_lab/lab/biaxial.hpp"
#include "pcc_lab/base/config.hpp"
#include "pcc_lab/lab/crack_analysis.hpp"
#include "pcc_lab/lab/flaws.hpp"
#include "pcc_lab/engine/simulation.hpp"

namespace pcc {

/// The sample's genesis quality as the JSON object `genesis` (null for samples saved without it).
nlohmann::ordered_json genesis_json(const GenesisQuality& q);
/// Summary JSON of a finished test (shared by CLI and ROS).
nlohmann::ordered_json summary_json(const Simulation& sim, const Config& cfg, const BiaxialSummary& s, double wall_seconds);
/// The crack analysis of a finished test (paper Section 4: sigma_i, n1 of Eq. 11, wing cracks per flaw tip,
/// rock-bridge coalescence, stages) added to a summary: the same keys from the CLI and from the ROS lab.
void add_crack_analysis(nlohmann::ordered_json& j, const Simulation& sim, const BiaxialTest& test,
                        const std::vector<Flaw>& flaws);
/// The crack-analysis keys of a result JSON (n1, first_crack_mode, tips, coalescence, ..., stages).
void crack_analysis_json(nlohmann::ordered_json& j, const CrackAnalysis& ca, std::size_t nflaws);
/// Mean particle diameter [m] (sets the crack analysis' default distances).
double mean_diameter(const std::vector<double>& radii);

}  // namespace pcc
