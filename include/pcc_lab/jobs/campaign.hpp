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
  std::string name() const;  ///< e.g. pH3_beta45_seed2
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

/// The `pcc_lab campaign` JSON of a report.
nlohmann::ordered_json campaign_json(const CampaignReport& r, const std::string& matrix, double confining_stress);

/// Only the summary (from the JSONs present), e.g. after a partial run.
void write_table8(const std::string& out_dir, const std::vector<CampaignCase>& cases);
/// The same summary from every flawed run in a folder of JSONs: a campaign's runs/ or the ROS load frame's
/// test files (scripts/run_campaign.py); written to out_dir. Returns the runs summarised (failed included).
int write_table8_from_folder(const std::string& runs_dir, const std::string& out_dir);

}  // namespace pcc
