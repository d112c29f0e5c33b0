// pcc_lab core: test campaigns. `table7`: the paper's flawed-sample matrix (Table 7): air, pH3, pH5, pH7,
// distilled water x bridge angle 45/75/105 deg, flaw angle 45 deg, 60 days, N seeds each. Unattended,
// resumable (a case whose JSON exists is skipped), parallel over cases (one thread per case). Each seed's
// virgin sample is generated once (OUT/samples/seed_N.h5) and every case of that seed corrodes and cuts
// its flaws from it, as lab samples come from one block.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pcc_lab/base/config.hpp"

namespace pcc {

struct CampaignCase {
  std::string solution;
  double beta_deg = 0;
  double days = 0;
  std::int64_t seed = 0;
  /// characterisation cases: the test type (ucs, brazilian, direct_tension, biaxial: the envelope's triaxial
  /// series); empty in a flawed matrix, which runs the base config's test
  std::string test_type;
  double confining_stress = -1;  ///< [Pa] the triaxial series' confinement (< 0: the base config's)
  /// pH3_beta45_seed2 (flawed matrices), pH3_60d_ucs_seed1, air_0d_triaxial10mpa_seed1 (characterisation)
  std::string name() const;
  std::string condition() const;  ///< the (solution, days) part: pH3_60d, air_0d
  std::string shape() const;      ///< the specimen: disc for brazilian, else rectangle
};

std::vector<CampaignCase> campaign_matrix(const std::string& matrix, int seeds, std::int64_t first_seed);

/// The loading condition a matrix uses unless told otherwise: table7 -> 0 Pa (uniaxial; docs/model.md
/// "Section 4: the loading condition").
double campaign_default_confinement(const std::string& matrix);

struct CampaignReport {
  int cases = 0, ran = 0, skipped = 0, failed = 0;
  int samples_generated = 0;
  double wall_seconds = 0;
  std::string table8_csv, table8_md;
};

/// Generates the seeds' samples (out_dir/samples/seed_N.h5, reused when present and made with the same
/// sample, genesis and material keys), runs every case of the matrix from them into
/// out_dir/runs/<case>.{h5,json} at base.test.confining_stress (a failed case leaves
/// runs/<case>.failed.json with its reason instead), then writes out_dir/table8.csv and out_dir/table8.md
/// (Table 8 layout) and out_dir/table8_details.csv.
CampaignReport run_campaign(const Config& base, const std::string& matrix, const std::string& out_dir, int seeds,
                            int workers, const std::function<void(const std::string&)>& log = {});
/// The same engine over a list of cases (the envelope's series): samples, runs (resumable, parallel) into
/// out_dir; `label` names the study in out_dir/campaign.json, `flaw_layout` the flaws of every case (empty:
/// none). Writes no summary (the caller does). rep.table8_* stay empty.
CampaignReport run_cases(const Config& base, const std::string& label, const std::vector<CampaignCase>& cases,
                         const std::string& out_dir, int workers, const std::string& flaw_layout = {},
                         const std::function<void(const std::string&)>& log = {});

/// The `pcc_lab campaign` JSON of a report.
nlohmann::ordered_json campaign_json(const CampaignReport& r, const std::string& matrix, double confining_stress);

/// Only the summary (from the JSONs present), e.g. after a partial run.
void write_table8(const std::string& out_dir, const std::vector<CampaignCase>& cases);
/// The same summary from every flawed run in a folder of JSONs: a campaign's runs/ or the ROS load frame's
/// test files (scripts/run_campaign.py); written to out_dir. Returns the runs summarised (failed included).
int write_table8_from_folder(const std::string& runs_dir, const std::string& out_dir);

}  // namespace pcc
