// pcc_lab core: pcc::Lab (lab.hpp), the lab procedure written once for the CLI and the ROS node.
#include "pcc_lab/jobs/lab.hpp"
#include "pcc_lab/lab/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include "pcc_lab/base/version.hpp"
#include "pcc_lab/io/hdf5_io.hpp"

namespace pcc {

const char* phase_name(LabPhase p, bool past_peak) {
  switch (p) {
    case LabPhase::idle: return "idle";
    case LabPhase::genesis: return "genesis";
    case LabPhase::sample_ready: return "sample_ready";
    case LabPhase::corroding: return "corroding";
    case LabPhase::confining: return "confining";
    case LabPhase::confined: return "confined";
    case LabPhase::loading: return past_peak ? "post_peak" : "loading";
    case LabPhase::done: return "done";
    case LabPhase::error: return "error";
  }
  return "error";
}

namespace {
double num_or_nan(const nlohmann::ordered_json& v) { return v.is_number() ? v.get<double>() : std::nan(""); }
}  // namespace

nlohmann::ordered_json LabRecord::to_json() const {
  nlohmann::ordered_json j;
  for_each_field<LabRecord>([&](const auto& fd) { j[fd.name] = this->*(fd.member); });  // NaN -> null
  j["flaws"] = nlohmann::ordered_json::array();
  for (const auto& f : flaws)
    j["flaws"].push_back({{"cx", f.cx}, {"cy", f.cy}, {"length", f.length}, {"aperture", f.aperture}, {"angle", f.angle}});
  if (!sample_file.empty()) j["sample_file"] = sample_file;
  return j;
}

LabRecord LabRecord::from_json(const nlohmann::ordered_json& j) {
  LabRecord r;
  try {
    for (const char* k : {"solution", "days", "bond_damage", "corrosion_cracks"})  // the treatment: required
      if (!j.contains(k)) throw InputError(std::string("lab record: no '") + k + "'");
    for_each_field<LabRecord>([&](const auto& fd) {
      using M = typename std::decay_t<decltype(fd)>::type;
      if (!j.contains(fd.name)) return;  // the others keep their defaults
      if constexpr (std::is_same_v<M, double>) r.*(fd.member) = num_or_nan(j.at(fd.name));  // null -> NaN
      else r.*(fd.member) = j.at(fd.name).template get<M>();
    });
    for (const auto& f : j.value("flaws", nlohmann::ordered_json::array())) {
      Flaw fl;
      fl.cx = f.at("cx").get<double>();
      fl.cy = f.at("cy").get<double>();
      fl.length = f.at("length").get<double>();
      fl.aperture = f.at("aperture").get<double>();
      fl.angle = f.at("angle").get<double>();
      r.flaws.push_back(fl);
    }
    r.sample_file = j.value("sample_file", std::string());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("lab record: ") + e.what());
  }
  return r;
}

Lab::Lab(const Config& base) : base_(base), cfg_(base), t0_(std::chrono::steady_clock::now()) {}
Lab::~Lab() = default;

Lab::Lab(const Lab& o)
    : base_(o.base_), cfg_(o.cfg_), sim_(o.sim_ ? std::make_unique<Simulation>(*o.sim_) : nullptr), record_(o.record_),
      genesis_(o.genesis_), corrosion_(o.corrosion_), summary_(o.summary_), reference_porosity_(o.reference_porosity_),
      phase_(o.phase()), t0_(o.t0_) {
  if (o.test_running()) throw InputError("lab: cannot copy a lab while its test runs");
}

void Lab::report(const std::string& ph, double f, const std::string& d, bool force) const {
  if (progress) progress({ph, f, sim_ ? sim_->step_count : 0, d, force});
}

// ------------------------------------------------------------------ preconditions (one place)
void Lab::require(LabAction a, LabPhase p) {
  static const char* names[] = {"generate_sample", "load_sample", "create_flaws", "corrode", "measure_porosity",
                                "save_sample", "set_confinement", "start_loading", "stop_loading", "get_summary",
                                "set_test_type", "creep_test"};
  const std::string what = names[static_cast<int>(a)];
  const std::string ph = std::string(" (phase ") + phase_name(p) + ")";
  const bool busy = p == LabPhase::genesis || p == LabPhase::corroding;  // a long action in progress
  const bool testing = p == LabPhase::confining || p == LabPhase::confined || p == LabPhase::loading;
  auto refuse = [&](const std::string& why) { throw InputError(what + ": " + why + ph); };
  const std::string running = testing ? "a test is already running; stop_loading or reset first"
                                      : std::string("a ") + (p == LabPhase::genesis ? "genesis" : "corrosion") +
                                            " is already running; stop_loading or reset first";
  switch (a) {
    case LabAction::generate:
    case LabAction::load:
      if (busy || testing) refuse(running);
      return;
    case LabAction::cut_flaws:
    case LabAction::corrode:
    case LabAction::creep:
    case LabAction::confine:
    case LabAction::set_test_type:
      if (p == LabPhase::idle) refuse("no sample (generate_sample or load_sample first)");
      if (busy || testing) refuse(running);
      if (p == LabPhase::done) refuse("the sample is already tested: generate or load a new one");
      if (p == LabPhase::error) refuse("the sample's test failed: generate or load a new one");
      return;
    case LabAction::measure_porosity:
      if (p == LabPhase::idle) refuse("no sample");
      if (busy) refuse(running);
      return;
    case LabAction::save:
      if (p == LabPhase::idle) refuse("no sample");
      if (busy || testing) refuse(running);
      return;
    case LabAction::start_loading:
      if (p != LabPhase::confining && p != LabPhase::confined) refuse("confine the sample first (set_confinement)");
      return;
    case LabAction::stop:
      if (!busy && !testing) refuse("no test running (nor a genesis or corrosion)");
      return;
    case LabAction::summary:
      if (p != LabPhase::done) refuse("no finished test yet");
      return;
  }
}

void Lab::check_cancel(const char* what) {
  if (interrupt) interrupt();
  if (cancel_.exchange(false)) throw InputError(std::string(what) + " cancelled");
}

bool Lab::test_running() const {
  const LabPhase p = phase();
  return test_ && (p == LabPhase::confining || p == LabPhase::confined || p == LabPhase::loading);
}

Simulation& Lab::sim() {
  if (!sim_) throw InputError("lab: no sample");
  return *sim_;
}
const Simulation& Lab::sim() const {
  if (!sim_) throw InputError("lab: no sample");
  return *sim_;
}
const BiaxialTest& Lab::test() const {
  if (!test_) throw InputError("lab: no test (confine the sample first)");
  return *test_;
}
const nlohmann::ordered_json& Lab::summary() const {
  if (summary_.is_null()) require(LabAction::summary, phase() == LabPhase::done ? LabPhase::idle : phase());
  return summary_;
}

// ------------------------------------------------------------------ the sample
void Lab::adopt(std::unique_ptr<Simulation> sim, const Config& cfg) {
  test_.reset();
  sim_ = std::move(sim);
  cfg_ = cfg;
  record_ = LabRecord{};
  corrosion_ = CorrosionReport{};
  summary_ = nullptr;
  try {  // the probe's reference for measure_porosity(): the sample as made or loaded
    reference_porosity_ = pcc::measure_porosity(*sim_, ProbeConfig{}).porosity;
  } catch (const std::exception&) {
    reference_porosity_ = std::nan("");
  }
  set_phase(LabPhase::sample_ready);
}

const GenesisReport& Lab::generate(const Config& cfg) {
  const LabPhase p = phase();
  require(LabAction::generate, p);
  cfg.validate();
  cancel_.store(false);
  t0_ = std::chrono::steady_clock::now();
  const Config box = specimen_box(cfg);  // a disc is generated as its square, then carved
  auto sim = std::make_unique<Simulation>(engine_params(box));
  const LabPhase before = p;
  set_phase(LabPhase::genesis);
  try {
    genesis_ = run_genesis(*sim, box, [&](const std::string& ph, double f, const std::string& d) {
      check_cancel("generate_sample");
      if (progress) progress({ph, f, sim->step_count, d, false});
    });
    if (box.sample.shape == "disc") carve_disc(*sim, box.sample.diameter, box.sample.loading_angle);
  } catch (...) {
    set_phase(before);  // the previous sample (if any) is kept
    throw;
  }
  adopt(std::move(sim), box);
  std::ostringstream os;
  os << sim_->particles.size() << " particles, " << sim_->bonds.size() << " bonds, porosity " << sim_->porosity();
  report("genesis", 1.0, os.str(), true);
  return genesis_;
}

void Lab::load(const std::string& path) {
  require(LabAction::load);
  // the sample's identity from the file, the lab's run settings
  std::unique_lock<std::mutex> lock(hdf5_mutex());
  const Config stored = read_stored_config(path);
  Config c = base_;
  c.seed = stored.seed;
  c.sample = stored.sample;
  c.genesis = stored.genesis;
  c.material = stored.material;
  c.validate();
  t0_ = std::chrono::steady_clock::now();
  auto sim = std::make_unique<Simulation>(engine_params(c));
  load_sample(path, *sim);
  const SampleTreatment t = read_sample_treatment(path);
  lock.unlock();
  adopt(std::move(sim), c);
  record_.sample_file = path;
  if (t.treated()) {  // a corroded sample reports its treatment
    record_.solution = t.solution;
    record_.days = t.days;
    record_.bond_damage = t.bond_damage;
    record_.corrosion_cracks = t.corrosion_cracks;
    cfg_.corrosion.solution = t.solution;
    cfg_.corrosion.days = t.days;
    set_phase(LabPhase::sample_ready);
  }
  report("genesis", 1.0, "sample loaded from " + path, true);
}

std::size_t Lab::cut_flaws(const std::string& layout, const std::vector<Flaw>& extra) {
  require(LabAction::cut_flaws);
  std::vector<Flaw> f;
  if (!layout.empty()) f = flaw_layout(layout, *sim_);
  f.insert(f.end(), extra.begin(), extra.end());
  if (f.empty()) throw InputError("create_flaws: give segments or a layout name");
  for (std::size_t k = 0; k < f.size(); ++k)  // issue 30: an infinite end point cut nothing and said success
    if (!(std::isfinite(f[k].cx) && std::isfinite(f[k].cy) && std::isfinite(f[k].length) && std::isfinite(f[k].angle) &&
          std::isfinite(f[k].aperture)))
      throw InputError("create_flaws: flaw " + std::to_string(k) + ": coordinates and aperture must be finite numbers");
  if (f.size() + record_.flaws.size() > kMaxFlaws)
    throw InputError("create_flaws: at most " + std::to_string(kMaxFlaws) + " flaws per sample (asked for " + std::to_string(f.size()) + ")");
  // a flaw set that removes most of the sample is not a flawed sample (issue 30: 20 000 flaws removed 1892 of
  // 2075 particles and reported success): refused, and the sample is left as it was
  auto before_flaws = std::make_unique<Simulation>(*sim_);
  const std::size_t n0 = sim_->particles.size();
  const std::size_t removed = create_flaws(*sim_, f, record_.flaws);  // also against the flaws already cut
  if (static_cast<double>(removed) > kMaxFlawFraction * static_cast<double>(n0)) {
    sim_ = std::move(before_flaws);
    throw InputError("create_flaws: the flaws would remove " + std::to_string(removed) + " of " + std::to_string(n0) +
                     " particles, more than " + std::to_string(static_cast<int>(kMaxFlawFraction * 100)) +
                     " % of the sample: refused (the sample is unchanged)");
  }
  record_.flaws.insert(record_.flaws.end(), f.begin(), f.end());
  set_phase(LabPhase::sample_ready);
  report("genesis", 1.0, std::to_string(f.size()) + " flaw(s): " + std::to_string(removed) + " particles removed", true);
  return removed;
}

const CorrosionReport& Lab::corrode(const CorrosionConfig& cc) {
  require(LabAction::corrode);
  if (!(cc.days >= 0)) throw InputError("corrode: days must be >= 0 (got " + std::to_string(cc.days) + ")");
  const bool active = cc.solution != "air" && cc.days > 0;
  if (active && record_.treated())
    throw InputError("corrode: the sample is already corroded (" + record_.solution + ", " + std::to_string(record_.days) +
                     " d); corroding a sample twice is not supported: start from the virgin sample");
  Config c = cfg_;
  c.corrosion = cc;
  c.validate();
  if (!active) {  // no immersion: the sample as it is (a saved corroded sample keeps its treatment)
    if (!record_.treated()) {
      record_.solution = cc.solution;
      record_.days = cc.days;
    }
    return corrosion_;
  }
  kinetics_from_config(c).damage(cc.days);  // validates the law and D_p before anything changes
  // the virtual NMR probe before the immersion (the uncorroded reference n0 of Eq. 1)
  try {
    record_.probe_porosity_before = pcc::measure_porosity(*sim_, ProbeConfig{}).porosity;
  } catch (const std::exception&) {
  }
  const LabPhase before = phase();
  cancel_.store(false);
  set_phase(LabPhase::corroding);
  report("corroding", 0.0, cc.solution + ", " + std::to_string(cc.days) + " d", true);
  // a cancelled (or failed) immersion is rolled back: the sample's record always equals its bonds' state
  // (issue 30: a cancelled corrode left every bond at D_p(first increment) while the record said air)
  auto before_corrosion = std::make_unique<Simulation>(*sim_);
  try {
    if (cc.axial_stress > 0 || cc.axial_stress_ratio > 0) corrosion_ = corrode_under_load(c);
    else corrosion_ = run_corrosion(*sim_, c, [&](int k, double D) {
      check_cancel("corrode");
      std::ostringstream os;
      os << "increment " << k << "/" << cc.increments << ", D_p = " << D;
      report("corroding", double(k) / cc.increments, os.str(), false);
    });
  } catch (...) {
    sim_ = std::move(before_corrosion);
    corrosion_record_.clear();
    set_phase(before);
    throw;
  }
  for (const auto& w : corrosion_.warnings) report("corroding", 1.0, "warning: " + w, true);
  cfg_.corrosion = cc;
  record_.solution = corrosion_.solution;
  record_.days = corrosion_.days;
  record_.bond_damage = corrosion_.bond_damage;
  record_.corrosion_cracks = corrosion_.corrosion_cracks;
  record_.warnings = corrosion_.warnings;
  record_.corrosion_model = cc.model;
  record_.corrosion_axial_stress = corrosion_.held_axial_stress;
  record_.time_to_failure_days = corrosion_.time_to_failure_days;
  set_phase(LabPhase::sample_ready);
  return corrosion_;
}

CorrosionReport Lab::corrode_under_load(const Config& c) {
  // corrosion under load (issue 28): the bath acts in simulated time while the sample carries the confinement
  // and a held axial stress (lab/creep.hpp, stress corrosion off); the strain against time is recorded
  const auto& cc = c.corrosion;
  double axial = cc.axial_stress;
  if (cc.axial_stress_ratio > 0) {  // a fraction of this sample's measured peak at the same confinement
    Lab copy(*this);
    copy.progress = progress;
    copy.cfg_.test.type = "biaxial";
    copy.confine(cc.confining_stress);
    copy.start_loading();
    RunControl ctl;
    copy.advance(ctl);
    axial = cc.confining_stress + cc.axial_stress_ratio * copy.test().summarize().peak_deviatoric_stress;
  }
  if (axial < cc.confining_stress)
    throw InputError("corrode: corrosion.axial_stress must be at least corrosion.confining_stress (the platens hold the larger stress)");
  HeldLoad load;
  load.confining_stress = cc.confining_stress;
  load.axial_stress = axial;
  load.max_days = cc.days;
  load.stress_corrosion = false;
  RunControl ctl;
  ctl.report_every = 2000;
  ctl.check_cancel = [&] { check_cancel("corrode"); };
  ctl.report = [&](const Fix& f, const Simulation&) { report("corroding", f.fraction(), f.detail(), false); };
  const std::size_t first = sim_->cracks.size();
  const CreepSummary s = run_held_load(*sim_, c, load, &corrosion_record_, ctl);
  CorrosionReport rep;
  rep.solution = cc.solution;
  rep.model = cc.model;
  rep.days = s.failed ? s.time_to_failure_days : cc.days;
  double sum = 0;
  for (double d : sim_->bonds.damage) sum += d;
  rep.bond_damage = sim_->bonds.size() ? sum / sim_->bonds.size() : 0.0;
  rep.corrosion_cracks = static_cast<std::int64_t>(sim_->cracks.size() - first);
  rep.steps = s.cycles;
  rep.under_load = true;
  rep.held_axial_stress = axial;
  rep.time_to_failure_days = s.time_to_failure_days;
  rep.creep_strain = s.creep_strain;
  if (s.failed) rep.warnings.push_back("the sample failed under the held load after " + std::to_string(s.time_to_failure_days) + " d: " + s.stop_reason);
  return rep;
}

const CreepSummary& Lab::creep(double stress_ratio, double peak, const std::string& solution, double max_days) {
  require(LabAction::creep);
  Config c = cfg_;
  c.creep.stress_ratio = stress_ratio;
  c.creep.max_days = max_days;
  c.corrosion.solution = solution;
  c.validate();
  if (c.test.type != "biaxial" && c.test.type != "ucs")
    throw InputError("creep: test.type must be biaxial or ucs (a held compression), got '" + c.test.type + "'");
  const double s3 = c.test.type == "ucs" ? 0.0 : c.test.confining_stress;
  const LabPhase before = phase();
  cancel_.store(false);
  if (!(peak > 0)) {  // the short-term strength of this very sample: a standard test on a copy of it
    Lab copy(*this);
    copy.progress = progress;
    copy.confine(s3);
    copy.start_loading();
    RunControl ctl;
    ctl.report_every = 500;
    ctl.check_cancel = [&] { check_cancel("creep_test"); };
    ctl.report = [&](const Fix& f, const Simulation&) { report("reference " + f.name(), copy.loading_fraction(), f.detail(), false); };
    copy.advance(ctl);
    peak = copy.test().summarize().peak_deviatoric_stress;
  }
  creep_peak_ = peak;
  HeldLoad load;
  load.confining_stress = s3;
  load.axial_stress = s3 + stress_ratio * peak;
  load.max_days = max_days;
  RunControl ctl;
  ctl.report_every = 2000;
  ctl.check_cancel = [&] { check_cancel("creep_test"); };
  ctl.report = [&](const Fix& f, const Simulation&) {
    const auto& h = static_cast<const HeldLoadTest&>(f);
    while (reported_creep_ < h.record().size()) {
      if (on_creep_sample) on_creep_sample(h.record()[reported_creep_]);
      ++reported_creep_;
    }
    report(f.name(), f.fraction(), f.detail(), false);
  };
  reported_creep_ = 0;
  set_phase(LabPhase::loading);
  try {
    creep_summary_ = run_held_load(*sim_, c, load, &creep_record_, ctl);
  } catch (...) {
    set_phase(before);
    throw;
  }
  for (; reported_creep_ < creep_record_.size(); ++reported_creep_)
    if (on_creep_sample) on_creep_sample(creep_record_[reported_creep_]);
  cfg_.creep = c.creep;
  nlohmann::ordered_json j;
  j["test_type"] = "creep";
  j["stress_ratio"] = stress_ratio;
  j["reference_peak_deviatoric_stress_mpa"] = peak / 1e6;
  j["solution"] = solution;
  j["corrosion_model"] = c.corrosion.model;
  const PscLaw law = psc_law(c);
  j["psc_beta1"] = law.beta1;
  j["psc_beta2"] = law.beta2;
  j["psc_activation_ratio"] = law.activation_ratio;
  j["psc_rate_factor"] = law.rate_factor;
  creep_summary_json(j, creep_summary_, creep_record_);
  j["particles"] = sim_->particles.size();
  j["bonds"] = sim_->bonds.size();
  j["seed"] = cfg_.seed;
  summary_ = std::move(j);
  set_phase(LabPhase::done);
  report("done", 1.0, creep_summary_.stop_reason, true);
  return creep_summary_;
}

PorosityMeasurement Lab::measure_porosity(const ProbeConfig& pc) const {
  require(LabAction::measure_porosity);
  return pcc::measure_porosity(*sim_, pc, reference_porosity_);
}

void Lab::save(const std::string& path) const {
  require(LabAction::save);
  std::map<std::string, std::string> extra;
  if (record_.treated()) {
    auto str = [](double v) {
      std::ostringstream os;
      os.precision(17);
      os << v;
      return os.str();
    };
    extra = {{"solution", record_.solution}, {"days", str(record_.days)}, {"bond_damage", str(record_.bond_damage)},
             {"corrosion_cracks", std::to_string(record_.corrosion_cracks)}};
  }
  if (record_.corrosion_axial_stress > 0) {  // corrosion under load: the held stress and the failure time
    std::ostringstream a, t;
    a.precision(17);
    t.precision(17);
    a << record_.corrosion_axial_stress;
    t << record_.time_to_failure_days;
    extra["corrosion_axial_stress"] = a.str();
    extra["time_to_failure_days"] = t.str();
  }
  if (record_.corrosion_model != "uniform") extra["corrosion_model"] = record_.corrosion_model;
  std::lock_guard<std::mutex> lock(hdf5_mutex());
  save_sample(path, *sim_, cfg_, extra, record_.corrosion_axial_stress > 0 ? &corrosion_record_ : nullptr);
}

void Lab::reset() {
  test_.reset();
  sim_.reset();
  cfg_ = base_;
  record_ = LabRecord{};
  corrosion_ = CorrosionReport{};
  summary_ = nullptr;
  reference_porosity_ = std::nan("");
  set_phase(LabPhase::idle);
}

// ------------------------------------------------------------------ the test
void Lab::make_test(const TestConfig& tc) {
  test_ = std::make_unique<BiaxialTest>(*sim_, tc);
  loading_fraction_ = 0;
  fraction_at_peak_ = -1;
  test_->set_hold(true);  // held at the confinement until start_loading()
  test_->on_sample = [this](const StressStrainSample& s) {
    if (on_sample) on_sample(s);
  };
  test_->on_phase = [this](BiaxialTest::Phase p) {
    if (p == BiaxialTest::Phase::loading) {
      set_phase(LabPhase::loading);
      report("loading", 0.0, "confined, axial loading starts", true);
    }
  };
}

void Lab::set_test_type(const std::string& type) {
  require(LabAction::set_test_type);
  pcc::test_type(type);  // throws InputError naming test.type
  const bool disc = !sim_->walls[kLeft].active && !sim_->walls[kRight].active;
  if ((type == "brazilian") != disc)
    throw InputError("set_test_type: test type " + type + " needs " + (disc ? "a rectangular specimen (this sample is a disc: the brazilian test)" : "a disc specimen (generate_sample with shape: disc)"));
  cfg_.test.type = type;
}

void Lab::confine(double confining_stress) {
  require(LabAction::confine);
  if (!(confining_stress >= 0) || confining_stress > 1e9)
    throw InputError("set_confinement: confining stress must be in [0, 1e9] Pa (got " + std::to_string(confining_stress) + ")");
  if (cfg_.test.type != "biaxial" && confining_stress != 0)
    throw InputError("set_confinement: the " + cfg_.test.type + " test is unconfined: the confining stress must be 0 (test.type biaxial for a confined test)");
  cfg_.test.confining_stress = confining_stress;
  // the virtual NMR probe at the start of the test, and Eq. 1's damage against the reading before corrosion
  try {
    if (std::isnan(record_.probe_porosity_before))
      record_.probe_porosity_before = pcc::measure_porosity(*sim_, ProbeConfig{}).porosity;
  } catch (const std::exception&) {
  }
  try {
    const auto m = pcc::measure_porosity(*sim_, ProbeConfig{}, record_.probe_porosity_before);
    record_.probe_porosity_after = m.porosity;
    record_.probe_damage_eq1 = m.damage_vs_reference;
  } catch (const std::exception&) {
  }
  sim_->update_timestep();
  // the test's cost before it starts: loading to the strain limit at this time step (plus the release
  // ramp of an unconfined test); refused past simulation.max_cycles, with both numbers
  const auto& tc = cfg_.test;
  estimated_cycles_ = check_test_cost("set_confinement", "test.axial_strain_rate", tc.axial_strain_rate, "test.max_axial_strain",
                                      tc.max_axial_strain, confining_stress < 1e-9 ? tc.release_steps : 0);
  make_test(cfg_.test);
  summary_ = nullptr;
  set_phase(LabPhase::confining);
}

double Lab::check_test_cost(const char* action, const char* rate_name, double rate, const char* strain_name,
                            double max_strain, double extra_cycles) const {
  // the one cycle-cost estimate: loading to the strain limit at the sample's time step, plus the release ramp
  const double est = max_strain / (rate * sim_->dt) + extra_cycles;
  const double limit = cfg_.simulation.max_cycles;
  if (limit > 0 && !(est <= limit)) {
    std::ostringstream os;
    os << action << ": the test would take about " << est << " cycles (" << strain_name << " " << max_strain << " at "
       << rate_name << " " << rate << " /s with a time step of " << sim_->dt << " s), above simulation.max_cycles = " << limit
       << ": refused (a faster rate, a smaller strain limit, or raise simulation.max_cycles; 0: no limit)";
    throw InputError(os.str());
  }
  return est;
}

void Lab::start_loading(double strain_rate, double stop_peak_fraction, double max_axial_strain) {
  require(LabAction::start_loading);
  if (test_->phase() != BiaxialTest::Phase::confining) throw InputError("start_loading: loading already started");
  check_loading_arguments("start_loading", strain_rate, stop_peak_fraction, max_axial_strain);
  const double rate = strain_rate > 0 ? strain_rate : cfg_.test.axial_strain_rate;
  // quasi-static loading (base/config.hpp): refused far from it, a warning in the summary near it
  if (strain_per_wave_transit(cfg_, rate) > kQuasiStaticMax)
    throw InputError("start_loading: " + quasi_static_message(cfg_, rate, kQuasiStaticMax,
                                                              strain_rate > 0 ? "strain_rate" : "test.axial_strain_rate"));
  test_warnings_.clear();
  if (strain_per_wave_transit(cfg_, rate) > kQuasiStaticWarn)
    test_warnings_.push_back("loading: " + quasi_static_message(cfg_, rate, kQuasiStaticWarn,
                                                                strain_rate > 0 ? "strain_rate" : "test.axial_strain_rate") +
                             ": inertia raises the peak and distorts E, nu and the crack-initiation stress "
                             "(halve the rate to check)");
  if (strain_rate > 0 || max_axial_strain > 0)  // a loading other than the config's: its cost again
    estimated_cycles_ = check_test_cost("start_loading", strain_rate > 0 ? "strain_rate" : "test.axial_strain_rate", rate,
                                        max_axial_strain > 0 ? "max_axial_strain" : "test.max_axial_strain",
                                        max_axial_strain > 0 ? max_axial_strain : cfg_.test.max_axial_strain, 0);
  test_->set_loading(strain_rate, stop_peak_fraction, max_axial_strain);
  test_->release_hold();
}

bool Lab::advance(std::int64_t cycles) {
  RunControl ctl;
  ctl.max_cycles = cycles;
  return advance(ctl);
}

bool Lab::advance(const RunControl& ctl) {
  if (!test_running()) throw InputError(std::string("lab: no test running (phase ") + phase_name(phase()) + ")");
  if (!test_->holding()) {
    try {
      if (test_->run(ctl)) {
        finish();
        return false;
      }
    } catch (...) {  // a blow-up: the sample is in no state to test again
      test_.reset();
      set_phase(LabPhase::error);
      throw;
    }
  }
  if (test_->holding()) set_phase(LabPhase::confined);  // frozen at the confinement until start_loading()
  return true;
}

double Lab::loading_fraction() {
  if (!test_) return loading_fraction_;
  if (test_->phase() == BiaxialTest::Phase::done) return loading_fraction_ = 1.0;
  if (test_->phase() == BiaxialTest::Phase::confining) return loading_fraction_ = 0.0;
  const auto cur = test_->current();
  const auto& tc = test_->test_config();
  const double peak = test_->peak_axial_stress();
  const double pre = 0.8 * std::min(0.99, cur.axial_strain / kExpectedPeakStrain);
  double f = pre;
  // past the peak once the stress has fallen 3 % below it: the drop towards the stop stress takes the rest
  if (past_peak()) {
    if (fraction_at_peak_ < 0) fraction_at_peak_ = std::max(loading_fraction_, pre);
    const double drop = (peak - cur.axial_stress) / (peak * (1.0 - tc.stop_at_fraction_of_peak));
    f = fraction_at_peak_ + (1.0 - fraction_at_peak_) * std::clamp(drop, 0.0, 1.0);
  }
  f = std::max(f, cur.axial_strain / tc.max_axial_strain);
  loading_fraction_ = std::clamp(std::max(loading_fraction_, f), 0.0, 0.999);
  return loading_fraction_;
}

bool Lab::past_peak() const {
  if (!test_ || test_->phase() != BiaxialTest::Phase::loading) return false;
  const double peak = test_->peak_axial_stress();
  return peak > test_->test_config().confining_stress && sim_->axial_stress() < (1.0 - kPostPeakDrop) * peak;
}

void Lab::stop(const std::string& why) {
  const LabPhase p = phase();
  require(LabAction::stop, p);
  if (p == LabPhase::genesis || p == LabPhase::corroding) {
    cancel();
    return;
  }
  test_->request_stop(why);
  test_->release_hold();  // a held test must take the cycle that stops it
}

void Lab::finish() {
  const auto s = test_->summarize();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  auto j = summary_json(*sim_, cfg_, s, wall);
  const auto rec = record_.to_json();
  for (const char* k : {"solution", "days", "bond_damage", "corrosion_cracks", "warnings", "probe_porosity_before",
                        "probe_porosity_after", "probe_damage_eq1"})
    j[k] = rec.at(k);
  for (const auto& w : test_warnings_) j["warnings"].push_back(w);
  for (const auto& w : s.warnings) j["warnings"].push_back("loading: " + w);
  {  // the calibrated instrument reading (probe.nmr_offset, probe.nmr_gain) and its Eq. 1 damage
    const auto& pc = cfg_.probe;
    const double a = nmr_porosity(record_.probe_porosity_before, pc.nmr_offset, pc.nmr_gain);
    const double b = nmr_porosity(record_.probe_porosity_after, pc.nmr_offset, pc.nmr_gain);
    j["probe_nmr_porosity_before"] = a;
    j["probe_nmr_porosity_after"] = b;
    j["probe_nmr_damage_eq1"] = (b - a) / (1 - a);
  }
  add_crack_analysis(j, *sim_, *test_, record_.flaws);
  if (!record_.sample_file.empty()) j["sample_file"] = record_.sample_file;  // the saved sample the run started from
  summary_ = std::move(j);
  set_phase(LabPhase::done);
  report("done", 1.0, "stop: " + s.stop_reason, true);
}

nlohmann::ordered_json Lab::test_info() const {
  nlohmann::ordered_json j;
  j["program"] = "pcc_lab";
  j["version"] = version();
  j["seed"] = cfg_.seed;
  j["config"] = cfg_.to_yaml();
  j["solution"] = record_.solution;
  j["days"] = record_.days;
  j["bond_damage"] = record_.bond_damage;
  j["confining_stress"] = cfg_.test.confining_stress;
  j["test_type"] = cfg_.test.type;
  j["shape"] = cfg_.sample.shape;
  j["particles"] = sim_ ? sim_->particles.size() : 0;
  j["bonds"] = sim_ ? sim_->bonds.size() : 0;
  j["flaws"] = record_.flaws.size();
  return j;
}

void Lab::checkpoint(const std::string& path) const {
  if (!test_running()) throw InputError("checkpoint: no test running");
  std::lock_guard<std::mutex> lock(hdf5_mutex());
  write_checkpoint(path, *sim_, cfg_, *test_, record_.to_json().dump());
}

void Lab::resume(const std::string& file) {
  if (test_running()) throw InputError("resume: a test is running");
  std::unique_lock<std::mutex> lock(hdf5_mutex());
  Config c = read_stored_config(file);
  c.simulation.threads = base_.simulation.threads;  // the thread count does not change results
  c.output = base_.output;
  t0_ = std::chrono::steady_clock::now();
  auto sim = std::make_unique<Simulation>(engine_params(c));
  Checkpoint cp = load_checkpoint(file, *sim);
  lock.unlock();
  nlohmann::ordered_json rec;
  try {
    rec = nlohmann::ordered_json::parse(cp.job_json);
  } catch (const std::exception& e) {
    throw InputError("checkpoint '" + file + "': unreadable job record: " + e.what());
  }
  LabRecord r = LabRecord::from_json(rec);
  const double ctx_strain = sim->context_axial_strain;
  const CrackCause ctx_cause = sim->context_cause;
  test_.reset();
  sim_ = std::move(sim);
  cfg_ = c;
  record_ = r;
  summary_ = nullptr;
  make_test(c.test);
  test_->restore(cp.test);
  test_->release_hold();  // a checkpointed test was running
  sim_->context_axial_strain = ctx_strain;  // the test's constructor resets the cycle context
  sim_->context_cause = ctx_cause;
  set_phase(test_->phase() == BiaxialTest::Phase::confining ? LabPhase::confining : LabPhase::loading);
  std::ostringstream os;
  os << "resumed from " << file << " at step " << sim_->step_count;
  report(phase() == LabPhase::confining ? "confining" : "loading", 0.0, os.str(), true);
}

}  // namespace pcc
