// pcc_lab lab layer: the summary of a test as JSON (summary.hpp).
#include "pcc_lab/lab/summary.hpp"

#include <limits>

#include "pcc_lab/lab/specimen.hpp"

#include <algorithm>
#include <cmath>

#include "pcc_lab/base/version.hpp"

namespace pcc {

namespace {
double mpa(double pa) { return pa / 1e6; }
}  // namespace

nlohmann::ordered_json genesis_json(const GenesisQuality& q) {
  if (!q.known) return nullptr;  // a sample saved before the record existed
  nlohmann::ordered_json g;
  GenesisQuality::for_each_field(q, [&](const char* name, const auto& v, const char*, const char*) { g[name] = v; });
  // derived
  g["radius_ratio"] = q.radius_min > 0 ? q.radius_max / q.radius_min : 0.0;
  g["bonds_per_particle"] = q.particles ? 2.0 * q.bonds / q.particles : 0.0;
  g["floaters_removed_fraction"] = q.placed > 0 ? double(q.floaters_removed) / q.placed : 0.0;
  return g;
}

nlohmann::ordered_json summary_json(const Simulation& sim, const Config& cfg, const BiaxialSummary& s, double wall_seconds) {
  nlohmann::ordered_json j;
  j["particles"] = sim.particles.size();
  j["bonds"] = sim.bonds.size();
  j["steps"] = sim.step_count;
  j["seed"] = cfg.seed;
  j["peak_axial_stress_mpa"] = mpa(s.peak_axial_stress);
  j["peak_deviatoric_stress_mpa"] = mpa(s.peak_deviatoric_stress);
  const TestType type = test_type(cfg.test.type);
  j["test_type"] = cfg.test.type;
  // the strength of each test type (docs/model.md "Test types"): UCS = peak platen stress (ISRM 1979);
  // Brazilian sigma_t = 2 P / (pi D t) (ISRM 1978), with the peak platen stress P/(D t); direct tension
  // sigma_t = F / A at the peak grip force
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (type == TestType::ucs) j["ucs_mpa"] = mpa(s.peak_axial_stress);
  if (type == TestType::brazilian) {
    j["tensile_strength_mpa"] = mpa(2.0 / 3.14159265358979323846 * s.peak_axial_stress);
    // the centre stress of the load spread over the flats' arcs (Hondros 1959): k x the ISRM value
    j["brazilian_arc_factor"] = brazilian_arc_factor(cfg.sample.loading_angle);
    j["tensile_strength_centre_mpa"] = brazilian_arc_factor(cfg.sample.loading_angle) * j["tensile_strength_mpa"].get<double>();
  }
  if (type == TestType::direct_tension) j["tensile_strength_mpa"] = mpa(s.peak_axial_stress);
  // E: not defined by the Brazilian test; nu: needs a lateral measure (biaxial, ucs)
  j["youngs_modulus_gpa"] = type == TestType::brazilian ? nan : s.youngs_modulus / 1e9;
  j["poisson_ratio"] = type == TestType::biaxial || type == TestType::ucs ? s.poisson_ratio : nan;
  j["crack_initiation_stress_mpa"] = mpa(s.crack_initiation_stress);  // NaN -> null: too few cracks
  j["first_bond_break_stress_mpa"] = mpa(s.first_bond_break_stress);  // NaN -> null: no crack
  j["tensile_cracks"] = s.tensile_cracks;
  j["shear_cracks"] = s.shear_cracks;
  j["confining_stress_mpa"] = mpa(cfg.test.confining_stress);
  j["axial_strain_at_peak"] = s.strain_at_peak;
  j["intact_bonds"] = sim.bonds.count_intact();
  j["loading_steps"] = s.loading_steps;
  j["confining_steps"] = s.confining_steps;
  j["cracks_before_loading"] = s.cracks_before_loading;
  j["spatial_sorts"] = s.spatial_sorts;
  j["timestep_s"] = sim.dt;
  j["stop_reason"] = s.stop_reason;
  j["threads"] = sim.threads();
  j["backend"] = sim.backend();
  j["version"] = version();
  j["wall_seconds"] = wall_seconds;
  j["residual_stress_mpa"] = mpa(s.residual_stress);
  j["axial_strain_at_stop"] = s.strain_at_stop;
  j["confinement_error_max_mpa"] = mpa(s.confinement_error_max);
  j["confinement_error_step_max_mpa"] = mpa(s.confinement_error_step_max);
  j["genesis"] = genesis_json(sim.genesis);
  return j;
}

double mean_diameter(const std::vector<double>& radii) {
  double dmean = 0;
  for (double R : radii) dmean += 2 * R;
  return dmean / static_cast<double>(std::max<std::size_t>(1, radii.size()));
}

void add_crack_analysis(nlohmann::ordered_json& j, const Simulation& sim, const BiaxialTest& test,
                        const std::vector<Flaw>& flaws) {
  // crack analysis (Section 4): n1 = sigma_i/sigma_p (Eq. 11), wing cracks, coalescence, stages
  CrackAnalysisParams prm;
  prm.onset_fraction = test.test_config().onset_crack_fraction;
  auto ca = analyse_cracks(sim.cracks, test.first_loading_crack(), test.record(), flaws, mean_diameter(sim.particles.r), prm);
  crack_analysis_json(j, ca, flaws.size());
}

void crack_analysis_json(nlohmann::ordered_json& j, const CrackAnalysis& ca, std::size_t nflaws) {
  j["n1"] = ca.n1;
  j["n1_first_break"] = ca.n1_first;
  j["first_crack_mode"] = ca.first_mode == CrackMode::tensile ? "tensile" : (ca.first_mode == CrackMode::shear ? "shear" : "none");
  j["flaws"] = nflaws;
  j["early_cracks_at_tips"] = ca.early_at_tips;
  j["early_tensile"] = ca.early_tensile;
  j["early_shear"] = ca.early_shear;
  j["early_crack_tips"] = ca.early_tip;  // per early crack: tip 2*flaw + end it starts at, -1: away from the tips
  j["crack_clusters"] = ca.clusters;
  j["largest_cluster"] = ca.largest_cluster;
  auto mode_name = [](CrackMode m) {
    return m == CrackMode::tensile ? "tensile" : (m == CrackMode::shear ? "shear" : "none");
  };
  j["first_tip_crack_stress_mpa"] = mpa(ca.first_tip_stress);
  j["first_tip_crack_mode"] = mode_name(ca.first_tip_mode);
  j["tips_first_tensile"] = ca.tips_first_tensile;
  j["tips"] = nlohmann::ordered_json::array();
  for (const auto& t : ca.tips)
    j["tips"].push_back({{"flaw", t.flaw}, {"end", t.end}, {"inner", t.inner},
                         {"first_stress_mpa", mpa(t.first_stress)}, {"first_ratio", t.first_ratio},
                         {"first_mode", mode_name(t.first_mode)}, {"pre_peak_cracks", t.pre_peak},
                         {"pre_peak_tensile", t.pre_peak_tensile}});
  j["bridge_cracks"] = ca.bridge_cracks;
  j["bridge_cracks_pre_peak"] = ca.bridge_cracks_pre_peak;
  j["coalescence"] = ca.coalescence;
  j["coalescence_stress_mpa"] = mpa(ca.coalescence_stress);
  j["coalescence_strain"] = ca.coalescence_strain;
  j["coalescence_ratio"] = ca.coalescence_ratio;
  j["coalescence_pre_peak"] = ca.coalescence_pre_peak;
  j["coalescence_stage"] = ca.coalescence_stage;
  j["flaws_linked"] = ca.flaws_linked;
  j["flaws_linked_stress_mpa"] = mpa(ca.flaws_linked_stress);
  j["stages"] = nlohmann::ordered_json::array();
  for (const auto& st : ca.stages)
    j["stages"].push_back({{"name", st.name}, {"start_strain", st.start_strain}, {"end_strain", st.end_strain},
                           {"start_stress_mpa", mpa(st.start_stress)}, {"end_stress_mpa", mpa(st.end_stress)},
                           {"tensile", st.tensile}, {"shear", st.shear}});
}

}  // namespace pcc
