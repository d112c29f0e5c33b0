// pcc_lab core: CLI/ROS jobs.
#include "pcc_lab/app.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "pcc_lab/corrosion.hpp"
#include "pcc_lab/crack_analysis.hpp"
#include <mutex>
#include "pcc_lab/hdf5_io.hpp"
#include "pcc_lab/lab.hpp"
#include "pcc_lab/probe.hpp"
#include "pcc_lab/version.hpp"

#ifndef PCC_LAB_DEFAULT_CONFIG
#define PCC_LAB_DEFAULT_CONFIG ""
#endif

namespace pcc {

std::string default_config_path() { return PCC_LAB_DEFAULT_CONFIG; }

Config default_config() {
  const std::string p = default_config_path();
  if (!p.empty() && std::ifstream(p).good()) return Config::from_file(p);
  return Config{};
}

namespace {
double mpa(double pa) { return pa / 1e6; }
}  // namespace

nlohmann::ordered_json genesis_json(const GenesisQuality& q) {
  if (!q.known) return nullptr;  // a sample saved before the record existed
  nlohmann::ordered_json g;
  g["particles"] = q.particles;
  g["radius_min_m"] = q.radius_min;
  g["radius_max_m"] = q.radius_max;
  g["radius_ratio"] = q.radius_min > 0 ? q.radius_max / q.radius_min : 0.0;
  g["porosity"] = q.porosity;
  g["coordination"] = q.coordination;
  g["bonds_per_particle"] = q.particles ? 2.0 * q.bonds / q.particles : 0.0;
  g["locked_in_bond_stress_ratio"] = q.locked_in_bond_stress_ratio;
  g["isotropic_stress_error"] = q.isotropic_stress_error;
  g["converged"] = q.converged;
  g["steps"] = q.steps;
  g["floaters_removed"] = q.floaters_removed;
  g["radius_scale"] = q.radius_scale;
  g["genesis_cracks"] = q.genesis_cracks;
  return g;
}

nlohmann::ordered_json summary_json(const Simulation& sim, const BiaxialSummary& s, double wall_seconds) {
  nlohmann::ordered_json j;
  j["particles"] = sim.particles.size();
  j["bonds"] = sim.bonds.size();
  j["steps"] = sim.step_count;
  j["seed"] = sim.config.seed;
  j["peak_axial_stress_mpa"] = mpa(s.peak_axial_stress);
  j["peak_deviatoric_stress_mpa"] = mpa(s.peak_deviatoric_stress);
  j["youngs_modulus_gpa"] = s.youngs_modulus / 1e9;
  j["poisson_ratio"] = s.poisson_ratio;
  j["crack_initiation_stress_mpa"] = mpa(s.crack_initiation_stress);  // NaN -> null: no crack
  j["tensile_cracks"] = s.tensile_cracks;
  j["shear_cracks"] = s.shear_cracks;
  j["confining_stress_mpa"] = mpa(sim.config.test.confining_stress);
  j["axial_strain_at_peak"] = s.strain_at_peak;
  j["intact_bonds"] = sim.bonds.count_intact();
  j["loading_steps"] = s.loading_steps;
  j["confining_steps"] = s.confining_steps;
  j["cracks_before_loading"] = s.cracks_before_loading;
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


void write_result(const std::string& path, const Simulation& sim, const BiaxialTest& test,
                  const nlohmann::ordered_json& summary, const std::vector<Flaw>& flaws) {
  std::lock_guard<std::mutex> lock(hdf5_mutex());
  H5Writer w(path);
  std::map<std::string, std::string> extra{{"kind", "biaxial_result"}};
  if (summary.contains("solution")) extra["solution"] = summary["solution"].get<std::string>();
  if (summary.contains("days")) {
    std::ostringstream os;
    os << summary["days"].get<double>();
    extra["days"] = os.str();
    extra["label"] = extra["solution"] + (extra["solution"] == "air" ? "" : ", " + os.str() + " d");
  }
  write_header(w, sim.config, extra);
  write_record(w, test.record());
  write_cracks(w, sim.cracks);
  w.attr("/cracks", "first_loading_crack", static_cast<std::int64_t>(test.first_loading_crack()));
  write_state(w, sim);
  w.group("/summary");
  for (const auto& kv : summary.items()) {
    if (kv.value().is_number_integer()) w.attr("/summary", kv.key(), static_cast<std::int64_t>(kv.value().get<long long>()));
    else if (kv.value().is_number()) w.attr("/summary", kv.key(), kv.value().get<double>());
    else if (kv.value().is_null()) w.attr("/summary", kv.key(), std::nan(""));
    else if (kv.value().is_string()) w.attr("/summary", kv.key(), kv.value().get<std::string>());
    else if (kv.value().is_array()) w.attr("/summary", kv.key(), kv.value().dump());
  }
  w.attr("/summary", "summary_json", summary.dump());
  if (!flaws.empty()) {
    w.group("/flaws");
    std::vector<double> x0, y0, x1, y1, ap;
    for (const auto& f : flaws) {
      double a, b, c, d;
      f.endpoints(a, b, c, d);
      x0.push_back(a); y0.push_back(b); x1.push_back(c); y1.push_back(d); ap.push_back(f.aperture);
    }
    w.dataset("/flaws/x0", x0, "m", "flaw start x");
    w.dataset("/flaws/y0", y0, "m", "flaw start y");
    w.dataset("/flaws/x1", x1, "m", "flaw end x");
    w.dataset("/flaws/y1", y1, "m", "flaw end y");
    w.dataset("/flaws/aperture", ap, "m", "flaw opening");
    std::vector<double> cx, cy, len, ang;
    for (const auto& f : flaws) {
      cx.push_back(f.cx); cy.push_back(f.cy); len.push_back(f.length); ang.push_back(f.angle);
    }
    w.dataset("/flaws/cx", cx, "m", "flaw centre x");
    w.dataset("/flaws/cy", cy, "m", "flaw centre y");
    w.dataset("/flaws/length", len, "m", "flaw length");
    w.dataset("/flaws/angle", ang, "rad", "flaw direction from +x");
  }
  w.close();
}

nlohmann::ordered_json run_genesis_job(const Config& cfg, const std::string& out, const AppProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Lab lab(cfg);
  lab.progress = progress;
  const GenesisReport rep = lab.generate(cfg);
  lab.save(out);
  const auto& sim = lab.sim();
  nlohmann::ordered_json j;
  j["particles"] = rep.particles;
  j["bonds"] = rep.bonds;
  j["floaters_removed"] = rep.floaters_removed;
  j["porosity"] = rep.porosity;
  j["bond_coordination"] = rep.particles ? 2.0 * rep.bonds / rep.particles : 0.0;
  j["contact_coordination"] = rep.coordination;
  j["isotropic_stress_mpa"] = mpa(rep.isotropic_stress);
  j["steps"] = rep.steps;
  j["seed"] = cfg.seed;
  j["genesis"] = genesis_json(sim.genesis);
  j["sample_file"] = out;
  j["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return j;
}

nlohmann::ordered_json run_corrode_job(const Config& cfg, const std::string& sample, const std::string& out,
                                       const AppProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Lab lab(cfg);
  lab.progress = progress;
  if (sample.empty()) lab.generate(cfg);
  else lab.load(sample);  // the sample keeps its identity: seed, geometry and material from the file
  const CorrosionReport rep = lab.corrode(cfg.corrosion);
  lab.save(out);
  const auto& sim = lab.sim();
  nlohmann::ordered_json j;
  j["particles"] = sim.particles.size();
  j["bonds"] = sim.bonds.size();
  j["intact_bonds"] = sim.bonds.count_intact();
  j["solution"] = lab.record().solution;
  j["days"] = lab.record().days;
  j["bond_damage"] = lab.record().bond_damage;
  j["corrosion_cracks"] = lab.record().corrosion_cracks;
  j["steps"] = rep.steps;
  j["seed"] = sim.config.seed;
  j["warnings"] = rep.warnings;
  j["sample_file"] = out;
  j["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
  auto ca = analyse_cracks(sim.cracks, test.first_loading_crack(), test.record(), flaws, mean_diameter(sim.particles.r));
  crack_analysis_json(j, ca, flaws.size());
}

void crack_analysis_json(nlohmann::ordered_json& j, const CrackAnalysis& ca, std::size_t nflaws) {
  j["n1"] = ca.n1;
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

nlohmann::ordered_json run_cracks_job(const std::string& result_file, const CrackAnalysisParams& params) {
  if (params.tip_distance < 0 || params.link_distance < 0 || params.bridge_halfwidth < 0 || params.touch_distance < 0)
    throw InputError("cracks: distances must be >= 0 (0: the default)");
  if (params.early_cracks < 0) throw InputError("cracks: --early-cracks must be >= 0");
  const StoredTest t = read_stored_test(result_file);
  const double d = mean_diameter(t.radii);
  auto ca = analyse_cracks(t.cracks, t.first_loading_crack, t.record, t.flaws, d, params);
  nlohmann::ordered_json j;
  j["result_file"] = result_file;
  j["peak_axial_stress_mpa"] = mpa(ca.sigma_p);
  j["crack_initiation_stress_mpa"] = mpa(ca.sigma_i);
  j["mean_diameter"] = d;
  j["tip_distance"] = params.tip_distance > 0 ? params.tip_distance : 3.0 * d;
  j["link_distance"] = params.link_distance > 0 ? params.link_distance : 1.5 * d;
  j["bridge_halfwidth"] = params.bridge_halfwidth;  // 0: half of each bridge's length
  j["touch_distance"] = params.touch_distance > 0 ? params.touch_distance : d;
  crack_analysis_json(j, ca, t.flaws.size());
  return j;
}


nlohmann::ordered_json run_biaxial_job(const BiaxialJob& job, const AppProgress& progress) {
  // The lab procedure (pcc::Lab, lab.hpp), in the order of the paper's experiments: sample, flaws,
  // immersion, confinement, axial loading.
  Lab lab(job.config);
  lab.progress = progress;
  if (!job.resume_file.empty()) {
    lab.resume(job.resume_file);
  } else {
    if (!job.sample_file.empty()) lab.load(job.sample_file);
    else lab.generate(job.config);
    if (!job.flaw_layout.empty() || !job.flaws.empty()) lab.cut_flaws(job.flaw_layout, job.flaws);
    lab.corrode(job.config.corrosion);
    lab.confine(job.config.test.confining_stress);
    lab.start_loading();
  }
  const double emax = lab.test().test_config().max_axial_strain;
  const bool checkpoints = job.checkpoint_every > 0 && !job.checkpoint_file.empty();
  std::int64_t k = 0;
  while (lab.advance()) {
    const auto& sim = lab.sim();
    const bool conf = lab.test().phase() == BiaxialTest::Phase::confining;
    // checkpoints at fixed cycles (multiples of checkpoint_every), so a resumed run writes them where the
    // uninterrupted one does
    if (checkpoints && sim.step_count % job.checkpoint_every == 0) {
      lab.checkpoint(job.checkpoint_file);
      if (progress)
        progress({conf ? "confining" : "loading", conf ? 0.0 : std::min(1.0, lab.test().current().axial_strain / emax),
                  sim.step_count, "checkpoint at step " + std::to_string(sim.step_count) + ": " + job.checkpoint_file, false});
    }
    if (++k % 200 != 0 || !progress) continue;
    const auto cur = lab.test().current();
    std::ostringstream os;
    if (conf) {
      os << "axial " << cur.axial_stress / 1e6 << " MPa, lateral " << cur.lateral_stress / 1e6 << " MPa";
      progress({"confining", 0.0, sim.step_count, os.str(), false});
    } else {
      os.setf(std::ios::fixed);
      os.precision(3);
      os << "strain " << 100 * cur.axial_strain << " %, axial " << cur.axial_stress / 1e6 << " MPa, cracks "
         << cur.tensile_cracks << " T / " << cur.shear_cracks << " S";
      progress({"loading", std::min(1.0, cur.axial_strain / emax), sim.step_count, os.str(), false});
    }
  }
  auto j = lab.summary();
  if (!job.result_file.empty()) {
    write_result(job.result_file, lab.sim(), lab.test(), j, lab.record().flaws);
    j["result_file"] = job.result_file;
  }
  return j;
}

}  // namespace pcc
