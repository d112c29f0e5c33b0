// pcc_lab core: the jobs behind the CLI commands and the ROS services (same code path, so the same
// config and seed give the same numbers through both).
#pragma once
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "pcc_lab/lab/biaxial.hpp"
#include "pcc_lab/base/config.hpp"
#include "pcc_lab/lab/crack_analysis.hpp"
#include "pcc_lab/lab/creep.hpp"
#include "pcc_lab/lab/flaws.hpp"
#include "pcc_lab/lab/genesis.hpp"
#include "pcc_lab/engine/simulation.hpp"
#include "pcc_lab/lab/summary.hpp"
#include "pcc_lab/pcc/probe.hpp"

namespace pcc {

struct AppStatus {
  std::string phase;  ///< genesis, confining, loading, done
  double fraction = 0;
  std::int64_t step = 0;
  std::string detail;
  bool force = false;  ///< print regardless of throttling (phase changes)
};
using AppProgress = std::function<void(const AppStatus&)>;

/// The shipped config/default.yaml if present (path fixed at build time), else built-in defaults.
Config default_config();
std::string default_config_path();

struct BiaxialJob {
  Config config;
  std::string flaw_layout;  ///< named flaw layout (flaws.hpp), applied after genesis (optional)
  std::vector<Flaw> flaws;  ///< explicit flaws, applied after genesis (optional)
  std::string sample_file;  ///< reuse a saved sample instead of genesis (optional)
  std::string result_file;  ///< HDF5 result (optional)
  std::string checkpoint_file;        ///< checkpoint written during the test (optional)
  std::int64_t checkpoint_every = 0;  ///< ... at every cycle that is a multiple of this (0: never)
  std::string resume_file;  ///< continue the test of this checkpoint (config, sample and stages from it)
};

/// Throws InputError when `out` is the same file as `in` (both given and `out` existing).
void refuse_output_over_input(const std::string& out, const std::string& in, const std::string& what);
/// A loaded sample keeps its own seed, geometry and genesis (issue 30: `--sample` silently ignored `--seed`
/// and `--set sample.*`): InputError naming the first of `assignments` ("key=value", the keys the user set)
/// under sample.* or genesis.*, or the seed when `seed_given`, whose value in `cfg` differs from the
/// sample file's own config. Values equal to the sample's pass (scripts that repeat the geometry).
void refuse_ignored_sample_keys(const std::string& sample_file, const Config& cfg, const std::vector<std::string>& assignments,
                                bool seed_given);
/// Genesis -> confinement -> loading -> analysis; returns the result JSON (keys documented in README).
/// Where a run's wall time goes [s] (a campaign's run JSON `phase_seconds`; issue 29): the sample (genesis or
/// load), the flaws, the corrosion, and the test (confinement and loading).
struct PhaseSeconds {
  double sample = 0, flaws = 0, corrosion = 0, test = 0;
};
nlohmann::ordered_json run_biaxial_job(const BiaxialJob& job, const AppProgress& progress = {}, PhaseSeconds* times = nullptr);
/// Genesis only; writes the sample file; returns a JSON summary.
nlohmann::ordered_json run_genesis_job(const Config& cfg, const std::string& out, const AppProgress& progress = {});

/// Corrode a saved sample (or a fresh genesis when `sample` is empty) and save it to `out`.
nlohmann::ordered_json run_corrode_job(const Config& cfg, const std::string& sample, const std::string& out,
                                       const AppProgress& progress = {});

/// `pcc_lab creep`: a held deviatoric stress creep.stress_ratio x the sample's peak (measured first on a copy of
/// the sample at test.confining_stress, unless peak_deviatoric_stress > 0) with stress corrosion (PSC) and the
/// bath corrosion.solution acting in simulated time (lab/creep.hpp); writes the creep result file if asked.
struct CreepJob {
  Config config;
  std::string sample_file;   ///< a saved sample instead of genesis (optional)
  std::string result_file;   ///< HDF5 creep result (optional)
  double peak_deviatoric_stress = 0;  ///< [Pa]; 0: measured on a copy of the sample
};
nlohmann::ordered_json run_creep_job(const CreepJob& job, const AppProgress& progress = {});
/// The creep summary as JSON (keys documented in docs/cli.md "creep").
void creep_summary_json(nlohmann::ordered_json& j, const CreepSummary& s, const std::vector<CreepSample>& rec);

/// `pcc_lab cracks`: re-analyse the cracks of a stored biaxial result file (HDF5 of `pcc_lab biaxial --out`,
/// the campaign's runs, or the ROS data logger's files if they hold /flaws) with the given parameters.
nlohmann::ordered_json run_cracks_job(const std::string& result_file, const CrackAnalysisParams& params);

/// `pcc_lab nmr`: Eq. 1 / Eq. 2 fits of the Table 2 NMR data (t = 0, D = 0 included), both damage measures.
nlohmann::ordered_json run_nmr_job(const std::string& table2_csv);
/// `pcc_lab probe`: the virtual NMR probe on a saved sample, against an uncorroded reference sample when
/// `reference_file` is not empty; the calibrated instrument reading from cfg.probe.
/// `out` (optional): an HDF5 file (kind probe_map) with the profile and the MRI-like maps under /probe.
nlohmann::ordered_json run_probe_job(const Config& cfg, const std::string& sample_file, const std::string& reference_file,
                                     const std::string& out = "");
/// The probe's settings from a config: the exposed faces (corrosion.exposed_faces), probe.profile_bins, map_cells.
ProbeConfig probe_config(const Config& c);
/// The probe's profile from the exposed faces inwards as JSON keys (profile_depth_edges_m, profile_porosity,
/// profile_damage, map_nx, map_ny).
void probe_profile_json(nlohmann::ordered_json& j, const PorosityMeasurement& m);
/// `pcc_lab damage`: D_p(t) of Eq. 9 for cfg.corrosion's solution, 0..days (90 when 0), held past the vertex.
nlohmann::ordered_json run_damage_job(const Config& cfg);

}  // namespace pcc
