// pcc_lab core: the characterisation of a rock (issue 27): the strength envelope of one condition
// (`pcc_lab envelope`: the triaxial series, Mohr-Coulomb and Hoek-Brown fits) and the summary of the
// `characterisation` campaign matrix (UCS, Brazilian and direct tension strengths and the envelope of each
// condition: OUT/characterisation.csv, .md, characterisation_points.csv). Runs come from the campaign engine
// (campaign.hpp run_cases: resumable, parallel over cases).
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/jobs/campaign.hpp"
#include "pcc_lab/lab/envelope.hpp"

namespace pcc {

/// The cases of one condition's envelope: ucs at sigma_3 = 0 (when listed), the biaxial test at the others
/// [Pa]; seeds base.seed, base.seed + 1, ...
std::vector<CampaignCase> envelope_cases(const Config& base, const std::vector<double>& confinements, int seeds);

/// The failure points (sigma_3, peak sigma_1) of the finished runs among `cases` (out_dir/runs/<case>.json).
std::vector<FailurePoint> failure_points(const std::string& out_dir, const std::vector<CampaignCase>& cases);

/// The fits as JSON: cohesion_mpa, friction_angle_deg, mc_sigma_c_mpa, hoek_brown_sigci_mpa, hoek_brown_mi,
/// their *_ci95 (95 % interval of the seed mean), the rms residuals and the point count.
nlohmann::ordered_json envelope_json(const EnvelopeFit& f);

/// `pcc_lab envelope`: run (or resume) the series into out_dir, fit, and write out_dir/envelope.json and
/// out_dir/envelope_points.csv. Returns the JSON (with ran, skipped, failed).
nlohmann::ordered_json run_envelope(const Config& base, const std::vector<double>& confinements, int seeds,
                                    const std::string& out_dir, int workers,
                                    const std::function<void(const std::string&)>& log = {});

/// The characterisation summary of the runs present: characterisation.csv (one row per condition),
/// characterisation.md and characterisation_points.csv (every failure point) in out_dir.
void write_characterisation(const std::string& out_dir, const std::vector<CampaignCase>& cases);

}  // namespace pcc
