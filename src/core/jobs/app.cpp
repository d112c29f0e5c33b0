// pcc_lab core: CLI/ROS jobs.
#include "pcc_lab/jobs/app.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pcc_lab/pcc/corrosion.hpp"
#include "pcc_lab/pcc/front.hpp"
#include "pcc_lab/lab/crack_analysis.hpp"
#include <mutex>
#include "pcc_lab/io/hdf5_io.hpp"
#include "pcc_lab/jobs/lab.hpp"
#include "pcc_lab/pcc/nmr.hpp"
#include "pcc_lab/pcc/probe.hpp"
#include "pcc_lab/base/paths.hpp"
#include "pcc_lab/base/version.hpp"

namespace pcc {

std::string default_config_path() { return share_file("config/default.yaml"); }

Config default_config() {
  const std::string p = default_config_path();
  if (!p.empty() && std::ifstream(p).good()) return Config::from_file(p);
  return Config{};
}

namespace {
double mpa(double pa) { return pa / 1e6; }
}  // namespace

nlohmann::ordered_json run_genesis_job(const Config& cfg, const std::string& out, const AppProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Lab lab(cfg);
  lab.progress = progress;
  const GenesisReport rep = lab.generate(cfg);
  lab.save(out);
  const auto& sim = lab.sim();
  nlohmann::ordered_json j;
  j["particles"] = sim.particles.size();  // the specimen's (a disc: after carving; genesis.particles: its square)
  j["bonds"] = sim.bonds.size();
  j["floaters_removed"] = rep.floaters_removed;
  j["porosity"] = rep.porosity;
  j["bond_coordination"] = rep.particles ? 2.0 * rep.bonds / rep.particles : 0.0;
  j["contact_coordination"] = rep.contact_coordination;  // at bonding; after relaxation: genesis.coordination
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
  refuse_output_over_input(out, sample, "corrode --out");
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
  j["corrosion_model"] = rep.model;
  if (rep.model == "front") {
    j["front_diffusivity"] = rep.front_diffusivity;
    j["front_rate_factor"] = rep.front_rate_factor;
    j["front_penetration_depth"] = rep.front_penetration_depth;
  }
  if (rep.under_load) {  // corrosion under load: the strain against simulated time
    j["held_axial_stress_mpa"] = rep.held_axial_stress / 1e6;
    j["time_to_failure_days"] = std::isfinite(rep.time_to_failure_days) ? nlohmann::ordered_json(rep.time_to_failure_days) : nlohmann::ordered_json();
    j["creep_strain"] = rep.creep_strain;
    nlohmann::ordered_json d = nlohmann::ordered_json::array(), e = nlohmann::ordered_json::array();
    for (const auto& r : lab.corrosion_record()) {
      d.push_back(r.days);
      e.push_back(r.creep_strain);
    }
    j["curve"] = {{"days", d}, {"creep_strain", e}};
  }
  j["seed"] = lab.config().seed;
  j["warnings"] = rep.warnings;
  j["sample_file"] = out;
  j["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return j;
}

nlohmann::ordered_json run_cracks_job(const std::string& result_file, const CrackAnalysisParams& params) {
  if (params.tip_distance < 0 || params.link_distance < 0 || params.bridge_halfwidth < 0 || params.touch_distance < 0)
    throw InputError("cracks: distances must be >= 0 (0: the default)");
  if (params.early_cracks < 0) throw InputError("cracks: early_cracks must be >= 0");
  const StoredTest t = read_stored_test(result_file);
  const double d = mean_diameter(t.radii);
  auto ca = analyse_cracks(t.cracks, t.first_loading_crack, t.record, t.flaws, d, params);
  nlohmann::ordered_json j;
  j["result_file"] = result_file;
  j["peak_axial_stress_mpa"] = mpa(ca.sigma_p);
  j["crack_initiation_stress_mpa"] = mpa(ca.sigma_i);
  j["first_bond_break_stress_mpa"] = mpa(ca.sigma_first);
  j["mean_diameter"] = d;
  j["tip_distance"] = params.tip_distance > 0 ? params.tip_distance : 3.0 * d;
  j["link_distance"] = params.link_distance > 0 ? params.link_distance : 1.5 * d;
  j["bridge_halfwidth"] = params.bridge_halfwidth;  // 0: half of each bridge's length
  j["touch_distance"] = params.touch_distance > 0 ? params.touch_distance : d;
  crack_analysis_json(j, ca, t.flaws.size());
  return j;
}


void refuse_output_over_input(const std::string& out, const std::string& in, const std::string& what) {
  std::error_code ec;
  if (!out.empty() && !in.empty() && std::filesystem::exists(out, ec) && std::filesystem::equivalent(out, in, ec))
    throw InputError(what + ": '" + out + "' is the input file itself; write to another file (outputs never replace their inputs)");
}

void refuse_ignored_sample_keys(const std::string& sample_file, const Config& cfg, const std::vector<std::string>& assignments,
                                bool seed_given) {
  if (sample_file.empty()) return;
  const Config stored = read_stored_config(sample_file);
  auto differs = [&](const std::string& key, const std::string& mine, const std::string& theirs, const std::string& given) {
    throw InputError(given + ": the sample '" + sample_file + "' was made with " + key + " " + theirs + ", not " + mine +
                     "; a loaded sample keeps its own seed, geometry and genesis (drop the option, or make a new sample)");
  };
  if (seed_given && cfg.seed != stored.seed)
    differs("seed", std::to_string(cfg.seed), std::to_string(stored.seed), "--seed");
  for (const auto& a : assignments) {
    const std::string key = a.substr(0, a.find('='));
    if (key.rfind("sample.", 0) != 0 && key.rfind("genesis.", 0) != 0) continue;
    std::string mine, theirs;
    try {
      mine = cfg.get(key);
      theirs = stored.get(key);
    } catch (const std::exception&) {
      continue;  // an old alias: Config::set already mapped it
    }
    if (mine != theirs) differs(key, mine, theirs, "--set " + a);
  }
}

nlohmann::ordered_json run_biaxial_job(const BiaxialJob& job, const AppProgress& progress, PhaseSeconds* times) {
  auto clock = std::chrono::steady_clock::now();
  auto lap = [&](double* slot) {  // the seconds since the last lap into *slot (when timed)
    const auto now = std::chrono::steady_clock::now();
    if (times && slot) *slot += std::chrono::duration<double>(now - clock).count();
    clock = now;
  };
  refuse_output_over_input(job.result_file, job.sample_file, "--out");
  refuse_output_over_input(job.result_file, job.resume_file, "--out");
  // The lab procedure (pcc::Lab, lab.hpp), in the order of the paper's experiments: sample, flaws,
  // immersion, confinement, axial loading.
  if (!job.flaw_layout.empty()) parse_flaw_layout(job.flaw_layout);  // a bad name fails now, not after genesis
  Lab lab(job.config);
  lab.progress = progress;
  if (!job.resume_file.empty()) {
    lab.resume(job.resume_file);
  } else {
    if (!job.sample_file.empty()) lab.load(job.sample_file);
    else lab.generate(job.config);
    lap(times ? &times->sample : nullptr);
    if (!job.flaw_layout.empty() || !job.flaws.empty()) lab.cut_flaws(job.flaw_layout, job.flaws);
    lap(times ? &times->flaws : nullptr);
    lab.corrode(job.config.corrosion);
    lap(times ? &times->corrosion : nullptr);
    lab.confine(job.config.test.confining_stress);
    lab.start_loading();
  }
  RunControl ctl;
  ctl.report_every = 200;
  ctl.max_cycles = -1;
  if (job.checkpoint_every > 0 && !job.checkpoint_file.empty()) {
    // checkpoints at fixed cycles (multiples of checkpoint_every), so a resumed run writes them where the
    // uninterrupted one does
    ctl.checkpoint_every = job.checkpoint_every;
    ctl.checkpoint = [&](const Simulation& sim) {
      lab.checkpoint(job.checkpoint_file);
      if (progress)
        progress({lab.test().name(), lab.test().phase() == BiaxialTest::Phase::confining ? 0.0 : lab.loading_fraction(),
                  sim.step_count, "checkpoint at step " + std::to_string(sim.step_count) + ": " + job.checkpoint_file, false});
    };
  }
  if (progress)
    ctl.report = [&](const Fix& test, const Simulation& sim) {
      const bool conf = lab.test().phase() == BiaxialTest::Phase::confining;
      progress({test.name(), conf ? 0.0 : lab.loading_fraction(), sim.step_count, test.detail(), false});
    };
  if (lab.holding()) lab.start_loading();  // a checkpoint of a test held at the confinement (the ROS load frame)
  lab.advance(ctl);                        // to the end of the test
  lap(times ? &times->test : nullptr);
  auto j = lab.summary();
  if (!job.result_file.empty()) {
    write_result(job.result_file, lab.sim(), lab.config(), lab.test(), j, lab.record().flaws);
    j["result_file"] = job.result_file;
  }
  return j;
}

nlohmann::ordered_json run_nmr_job(const std::string& path) {
  using nlohmann::ordered_json;
  const auto rows = load_table2(path);
  ordered_json j;
  j["data_file"] = path;
  j["rows"] = ordered_json::array();
  for (const auto& r : rows)
    j["rows"].push_back({{"solution", r.solution}, {"days", r.days}, {"n0", r.n0}, {"n", r.n},
                         {"damage_eq1", porosity_damage(r.n0, r.n)}, {"change_rate", porosity_change_rate(r.n0, r.n)}});
  j["fits"] = ordered_json::array();
  for (const auto& s : table2_solutions(rows))
    for (auto m : {DamageMeasure::damage_eq1, DamageMeasure::change_rate}) {
      const auto f = fit_damage_law(rows, s, m);
      j["fits"].push_back({{"solution", s}, {"measure", m == DamageMeasure::damage_eq1 ? "damage_eq1" : "change_rate"},
                           {"a1", f.a1}, {"a2", f.a2}, {"c", f.c}, {"rms_residual", f.rms_residual}, {"residuals", f.residuals},
                           {"n", f.n}, {"t", f.t}, {"D", f.y}, {"fitted", f.fitted}});
    }
  return j;
}

ProbeConfig probe_config(const Config& c) {
  ProbeConfig pc;
  pc.faces = exposed_faces(c.corrosion.exposed_faces);
  pc.profile_bins = c.probe.profile_bins;
  pc.map_cells = c.probe.map_cells;
  return pc;
}

namespace {
nlohmann::ordered_json nan_null(const std::vector<double>& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json());
  return a;
}
}  // namespace

void probe_profile_json(nlohmann::ordered_json& j, const PorosityMeasurement& m) {
  j["profile_depth_edges_m"] = m.profile_depth_edges;
  j["profile_porosity"] = nan_null(m.profile_porosity);
  j["profile_damage"] = nan_null(m.profile_damage);
  j["map_nx"] = m.map_nx;
  j["map_ny"] = m.map_ny;
}

void write_probe_map(const std::string& path, const Config& c, const PorosityMeasurement& m, const std::string& sample_file) {
  H5Writer w(path);
  write_header(w, c, {{"kind", "probe_map"}, {"sample_file", sample_file}});
  w.group("/probe");
  w.dataset("/probe/profile_depth_edges", m.profile_depth_edges, "m", "depth from the nearest exposed face, bin edges");
  w.dataset("/probe/profile_porosity", m.profile_porosity, "-", "pore fraction per depth bin (NaN: empty)");
  w.dataset("/probe/profile_damage", m.profile_damage, "-", "mean bond damage per depth bin (NaN: no bond)");
  w.dataset("/probe/map_damage", m.map_damage, "-", "MRI-like map: mean bond damage per cell, map_ny rows of map_nx, row-major from the bottom-left");
  w.dataset("/probe/map_porosity", m.map_porosity, "-", "MRI-like map: pore fraction per cell, the same layout");
  w.attr("/probe", "map_nx", static_cast<std::int64_t>(m.map_nx));
  w.attr("/probe", "map_ny", static_cast<std::int64_t>(m.map_ny));
  w.attr("/probe", "porosity", m.porosity);
  w.close();
}

nlohmann::ordered_json run_probe_job(const Config& c, const std::string& sample_file, const std::string& reference_file,
                                     const std::string& out) {
  auto measure = [&](const std::string& path, double reference) {
    Lab lab(c);
    lab.load(path);  // the sample's own geometry and material
    return measure_porosity(lab.sim(), probe_config(c), reference);
  };
  const double ref = reference_file.empty() ? std::nan("") : measure(reference_file, std::nan("")).porosity;
  const auto m = measure(sample_file, ref);
  nlohmann::ordered_json j;
  j["sample_file"] = sample_file;
  j["porosity"] = m.porosity;
  j["reference_porosity"] = ref;
  j["damage_eq1"] = m.damage_vs_reference;
  // the calibrated instrument reading (probe.nmr_offset, probe.nmr_gain of the effective config)
  const double nn = nmr_porosity(m.porosity, c.probe.nmr_offset, c.probe.nmr_gain);
  j["nmr_porosity"] = nn;
  j["nmr_reference_porosity"] = nullptr;
  j["nmr_damage_eq1"] = nullptr;
  if (!std::isnan(ref)) {
    const double n0 = nmr_porosity(ref, c.probe.nmr_offset, c.probe.nmr_gain);
    j["nmr_reference_porosity"] = n0;
    j["nmr_damage_eq1"] = (nn - n0) / (1 - n0);
  }
  j["pores"] = m.pores;
  j["pore_size_edges_m"] = m.pore_size_edges;
  j["pore_size_counts"] = m.pore_size_counts;
  j["t2_edges_s"] = m.t2_edges;
  j["t2_amplitude"] = m.t2_amplitude;
  probe_profile_json(j, m);
  j["map_damage"] = nan_null(m.map_damage);
  j["map_porosity"] = nan_null(m.map_porosity);
  if (!out.empty()) {
    write_probe_map(out, c, m, sample_file);
    j["map_file"] = out;
  }
  return j;
}

nlohmann::ordered_json run_damage_job(const Config& c) {
  using nlohmann::ordered_json;
  const auto kin = kinetics_from_config(c);
  ordered_json j;
  j["solution"] = kin.solution;
  j["b1"] = kin.b1;
  j["b2"] = kin.b2;
  j["c"] = kin.c;
  j["vertex_days"] = std::isfinite(kin.vertex()) ? ordered_json(kin.vertex()) : ordered_json(nullptr);
  j["days"] = ordered_json::array();
  j["bond_damage"] = ordered_json::array();
  const double tmax = c.corrosion.days > 0 ? c.corrosion.days : 90.0;
  for (int k = 0; k <= 90; ++k) {
    const double t = tmax * k / 90.0;
    j["days"].push_back(t);
    j["bond_damage"].push_back(kin.damage(t));
  }
  std::vector<std::string> warnings;  // as in the biaxial JSON: vertex hold, beyond the 60-day data
  j["damage_at_days"] = kin.damage(tmax, &warnings);
  j["warnings"] = warnings;
  return j;
}

}  // namespace pcc
