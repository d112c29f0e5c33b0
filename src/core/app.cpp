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

namespace {
std::mutex& hdf5_mutex() {  // the HDF5 library of Debian is not thread-safe: campaigns write one at a time
  static std::mutex m;
  return m;
}
}  // namespace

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
  Simulation sim(cfg);
  auto rep = run_genesis(sim, [&](const std::string& ph, double f, const std::string& d) {
    if (progress) progress({ph, f, sim.step_count, d, false});
  });
  save_sample(out, sim);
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
  Simulation sim(cfg);
  if (sample.empty()) {
    run_genesis(sim);
  } else {
    // the sample keeps its identity: its seed and geometry are recorded, not the current config's
    const Config stored = load_sample(sample, sim);
    const SampleTreatment before = read_sample_treatment(sample);
    if (before.treated())
      throw InputError("corrode: '" + sample + "' is already corroded (" + before.solution + ", " +
                       std::to_string(before.days) + " d); corroding a sample twice is not supported: start from the virgin sample");
    sim.config.seed = stored.seed;
    sim.config.sample = stored.sample;
    sim.config.genesis = stored.genesis;
  }
  sim.update_timestep();
  auto rep = run_corrosion(sim, cfg, [&](int k, double D) {
    std::ostringstream os;
    os << "increment " << k << "/" << cfg.corrosion.increments << ", D_p = " << D;
    if (progress) progress({"corroding", double(k) / cfg.corrosion.increments, sim.step_count, os.str(), false});
  });
  {
    std::ostringstream d, c;
    d.precision(17);
    d << rep.bond_damage;
    c << rep.corrosion_cracks;
    std::ostringstream dd;
    dd.precision(17);
    dd << rep.days;
    save_sample(out, sim, {{"solution", rep.solution}, {"days", dd.str()}, {"bond_damage", d.str()}, {"corrosion_cracks", c.str()}});
  }
  nlohmann::ordered_json j;
  j["particles"] = sim.particles.size();
  j["bonds"] = sim.bonds.size();
  j["intact_bonds"] = sim.bonds.count_intact();
  j["solution"] = rep.solution;
  j["days"] = rep.days;
  j["bond_damage"] = rep.bond_damage;
  j["corrosion_cracks"] = rep.corrosion_cracks;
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

namespace {
double num_or_nan(const nlohmann::ordered_json& v) { return v.is_number() ? v.get<double>() : std::nan(""); }
}  // namespace

nlohmann::ordered_json run_biaxial_job(const BiaxialJob& job, const AppProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Simulation sim(job.config);
  auto report = [&](const std::string& ph, double f, const std::string& d, bool force) {
    if (progress) progress({ph, f, sim.step_count, d, force});
  };
  // What the test needs from the stages before it (flaws, corrosion, probe readings), kept as JSON so a
  // checkpoint carries it and a resumed run reports exactly what the uninterrupted one would.
  nlohmann::ordered_json pre;
  std::vector<Flaw> flaws;
  Config cfg = job.config;
  BiaxialTestState resume_state;
  SampleTreatment sample_treatment;  // what a saved sample has been through (corrode --out)
  const bool resuming = !job.resume_file.empty();
  if (resuming) {
    Checkpoint cp;
    {
      std::lock_guard<std::mutex> lock(hdf5_mutex());
      cp = load_checkpoint(job.resume_file, sim);
    }
    cfg = cp.config;
    cfg.simulation.threads = job.config.simulation.threads;  // the thread count does not change results
    cfg.output = job.config.output;
    sim.config.simulation.threads = cfg.simulation.threads;
    sim.set_threads(cfg.simulation.threads);
    resume_state = cp.test;
    try {
      pre = nlohmann::ordered_json::parse(cp.job_json);
    } catch (const std::exception& e) {
      throw InputError("checkpoint '" + job.resume_file + "': unreadable job record: " + e.what());
    }
    for (const auto& f : pre.value("flaws", nlohmann::ordered_json::array())) {
      Flaw fl;
      fl.cx = f.at("cx").get<double>();
      fl.cy = f.at("cy").get<double>();
      fl.length = f.at("length").get<double>();
      fl.aperture = f.at("aperture").get<double>();
      fl.angle = f.at("angle").get<double>();
      flaws.push_back(fl);
    }
    std::ostringstream os;
    os << "resumed from " << job.resume_file << " at step " << sim.step_count;
    report(resume_state.phase == 0 ? "confining" : "loading", 0.0, os.str(), true);
  } else {
    if (!job.sample_file.empty()) {
      const Config stored = load_sample(job.sample_file, sim);
      sim.config.seed = stored.seed;  // the sample's identity, whatever --seed says
      sample_treatment = read_sample_treatment(job.sample_file);
      if (sample_treatment.treated() && job.config.corrosion.solution != "air" && job.config.corrosion.days > 0)
        throw InputError("biaxial: '" + job.sample_file + "' is already corroded (" + sample_treatment.solution + ", " +
                         std::to_string(sample_treatment.days) + " d); corroding it again is not supported");
      report("genesis", 1.0, "sample loaded from " + job.sample_file, true);
    } else {
      run_genesis(sim, [&](const std::string& ph, double f, const std::string& d) { report(ph, f, d, false); });
      std::ostringstream os;
      os << sim.particles.size() << " particles, " << sim.bonds.size() << " bonds, porosity " << sim.porosity();
      report("genesis", 1.0, os.str(), true);
    }
    // pre-existing flaws (Section 4), cut before corrosion and loading
    flaws = job.flaws;
    if (!job.flaw_layout.empty()) {
      auto f = flaw_layout(job.flaw_layout, sim);
      flaws.insert(flaws.end(), f.begin(), f.end());
    }
    if (!flaws.empty()) {
      const auto removed = create_flaws(sim, flaws);
      report("genesis", 1.0, std::to_string(flaws.size()) + " flaw(s): " + std::to_string(removed) + " particles removed", true);
    }
    // virtual NMR probe before corrosion (the uncorroded reference n0)
    double n0 = std::nan(""), n1p = std::nan(""), dnmr = std::nan("");
    try {
      n0 = measure_porosity(sim, ProbeConfig{}).porosity;
    } catch (const std::exception&) {
    }
    // chemical corrosion before loading (paper: immersion, then the triaxial test)
    CorrosionReport corr;
    corr.solution = job.config.corrosion.solution;
    corr.days = job.config.corrosion.days;
    if (corr.solution != "air" && corr.days > 0) {
      report("corroding", 0.0, corr.solution + ", " + std::to_string(corr.days) + " d", true);
      corr = run_corrosion(sim, job.config, [&](int k, double D) {
        std::ostringstream os;
        os << "increment " << k << "/" << job.config.corrosion.increments << ", D_p = " << D;
        report("corroding", double(k) / job.config.corrosion.increments, os.str(), false);
      });
      for (const auto& w : corr.warnings) report("corroding", 1.0, "warning: " + w, true);
    }
    try {
      auto m = measure_porosity(sim, ProbeConfig{}, n0);
      n1p = m.porosity;
      dnmr = m.damage_vs_reference;
    } catch (const std::exception&) {
    }
    if (sample_treatment.treated() && !(corr.solution != "air" && corr.days > 0)) {  // corroded before, saved
      corr.solution = sample_treatment.solution;
      corr.days = sample_treatment.days;
      corr.bond_damage = sample_treatment.bond_damage;
      corr.corrosion_cracks = sample_treatment.corrosion_cracks;
    }
    pre["solution"] = corr.solution;
    pre["days"] = corr.days;
    pre["bond_damage"] = corr.bond_damage;
    pre["corrosion_cracks"] = corr.corrosion_cracks;
    pre["warnings"] = corr.warnings;
    pre["probe_porosity_before"] = n0;
    pre["probe_porosity_after"] = n1p;
    pre["probe_damage_eq1"] = dnmr;
    pre["flaws"] = nlohmann::ordered_json::array();
    for (const auto& f : flaws)
      pre["flaws"].push_back({{"cx", f.cx}, {"cy", f.cy}, {"length", f.length}, {"aperture", f.aperture}, {"angle", f.angle}});
    sim.update_timestep();
  }
  const double ctx_strain = sim.context_axial_strain;
  const CrackCause ctx_cause = sim.context_cause;
  BiaxialTest test(sim, cfg.test);
  if (resuming) {
    test.restore(resume_state);
    sim.context_axial_strain = ctx_strain;  // the test's constructor resets the cycle context
    sim.context_cause = ctx_cause;
  }
  const double emax = test.test_config().max_axial_strain;
  test.on_phase = [&](BiaxialTest::Phase p) {
    if (p == BiaxialTest::Phase::loading) report("loading", 0.0, "confined, axial loading starts", true);
  };
  // checkpoints at fixed cycles (multiples of checkpoint_every), so a resumed run writes them where the
  // uninterrupted one does; the job record travels with them
  const std::string pre_text = pre.dump();
  auto checkpoint = [&]() {
    std::lock_guard<std::mutex> lock(hdf5_mutex());
    write_checkpoint(job.checkpoint_file, sim, test, pre_text);
  };
  std::int64_t k = 0;
  while (test.advance()) {
    if (job.checkpoint_every > 0 && !job.checkpoint_file.empty() && sim.step_count % job.checkpoint_every == 0) {
      checkpoint();
      const bool conf = test.phase() == BiaxialTest::Phase::confining;
      report(conf ? "confining" : "loading", conf ? 0.0 : std::min(1.0, test.current().axial_strain / emax),
             "checkpoint at step " + std::to_string(sim.step_count) + ": " + job.checkpoint_file, false);
    }
    if (++k % 200 != 0 || !progress) continue;
    auto cur = test.current();
    std::ostringstream os;
    if (test.phase() == BiaxialTest::Phase::confining) {
      os << "axial " << cur.axial_stress / 1e6 << " MPa, lateral " << cur.lateral_stress / 1e6 << " MPa";
      report("confining", 0.0, os.str(), false);
    } else {
      os.setf(std::ios::fixed);
      os.precision(3);
      os << "strain " << 100 * cur.axial_strain << " %, axial " << cur.axial_stress / 1e6 << " MPa, cracks "
         << cur.tensile_cracks << " T / " << cur.shear_cracks << " S";
      report("loading", std::min(1.0, cur.axial_strain / emax), os.str(), false);
    }
  }
  auto s = test.summarize();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto j = summary_json(sim, s, wall);
  j["solution"] = pre.at("solution");
  j["days"] = pre.at("days");
  j["bond_damage"] = pre.at("bond_damage");
  j["corrosion_cracks"] = pre.at("corrosion_cracks");
  j["warnings"] = pre.at("warnings");
  const double n0 = num_or_nan(pre.at("probe_porosity_before")), n1p = num_or_nan(pre.at("probe_porosity_after"));
  j["probe_porosity_before"] = n0;
  j["probe_porosity_after"] = n1p;
  j["probe_damage_eq1"] = num_or_nan(pre.at("probe_damage_eq1"));
  {  // the calibrated instrument reading (probe.nmr_offset, probe.nmr_gain) and its Eq. 1 damage
    const auto& pc = cfg.probe;
    const double a = nmr_porosity(n0, pc.nmr_offset, pc.nmr_gain), b = nmr_porosity(n1p, pc.nmr_offset, pc.nmr_gain);
    j["probe_nmr_porosity_before"] = a;
    j["probe_nmr_porosity_after"] = b;
    j["probe_nmr_damage_eq1"] = (b - a) / (1 - a);
  }
  add_crack_analysis(j, sim, test, flaws);
  if (!job.sample_file.empty()) j["sample_file"] = job.sample_file;  // the saved sample the run started from
  if (!job.result_file.empty()) {
    write_result(job.result_file, sim, test, j, flaws);
    j["result_file"] = job.result_file;
  }
  report("done", 1.0, "stop: " + s.stop_reason, true);
  return j;
}

}  // namespace pcc
