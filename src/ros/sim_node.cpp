// pcc_sim_node: the simulation node of the virtual lab. A thin ROS wrapper over the core library: it owns
// one pcc::Simulation, runs it in a worker thread, and exposes the lab's services and topics (see
// README). The same config and seed give the same numbers as `pcc_lab biaxial`: the node calls the same
// core functions in the same order (genesis, corrosion, update_timestep, BiaxialTest).
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <cstdio>
#include <sstream>
#include <thread>

#include "pcc_lab/CrackCounts.h"
#include "pcc_lab/CrackEvent.h"
#include "pcc_lab/LabStatus.h"
#include "pcc_lab/StressStrain.h"
#include "pcc_lab/Corrode.h"
#include "pcc_lab/CreateFlaws.h"
#include "pcc_lab/GenerateSample.h"
#include "pcc_lab/GetSummary.h"
#include "pcc_lab/MeasurePorosity.h"
#include "pcc_lab/SampleFile.h"
#include "pcc_lab/SetConfinement.h"
#include "pcc_lab/StartLoading.h"
#include "pcc_lab/app.hpp"
#include "pcc_lab/corrosion.hpp"
#include "pcc_lab/flaws.hpp"
#include "pcc_lab/hdf5_io.hpp"
#include "pcc_lab/probe.hpp"
#include "pcc_lab/version.hpp"

namespace {

using Clock = std::chrono::steady_clock;

class SimNode {
 public:
  SimNode() : nh_(), pnh_("~") {
    std::string cfg_path;
    pnh_.param<std::string>("config", cfg_path, "");
    base_ = cfg_path.empty() ? pcc::default_config() : pcc::Config::from_file(cfg_path);
    // ~overrides: "key=value" assignments, as a list or one string separated by spaces, commas or ';'
    std::vector<std::string> sets;
    if (!pnh_.getParam("overrides", sets)) {
      std::string text;
      pnh_.param<std::string>("overrides", text, "");
      for (char& ch : text)
        if (ch == '[' || ch == ']' || ch == ',' || ch == ';' || ch == '\'' || ch == '"') ch = ' ';
      std::istringstream is(text);
      std::string tok;
      while (is >> tok) sets.push_back(tok);
    }
    for (const auto& s : sets) base_.set(s);
    int seed = -1, threads = -1;
    pnh_.param("seed", seed, -1);
    pnh_.param("threads", threads, -1);
    if (seed >= 0) base_.seed = seed;
    if (threads >= 0) base_.simulation.threads = threads;
    base_.output.progress = false;
    base_.validate();
    cfg_ = base_;
    pnh_.param<std::string>("frame_id", frame_, "map");
    pnh_.param("marker_period", marker_period_, 0.5);
    pnh_.param<std::string>("color_field", color_field_, "displacement");
    pnh_.param("status_period", status_period_, 0.2);

    pub_ss_ = nh_.advertise<pcc_lab::StressStrain>("stress_strain", 1000);
    pub_crack_ = nh_.advertise<pcc_lab::CrackEvent>("cracks", 10000);
    pub_counts_ = nh_.advertise<pcc_lab::CrackCounts>("crack_counts", 10);
    pub_status_ = nh_.advertise<pcc_lab::LabStatus>("lab_status", 10, true);
    pub_info_ = nh_.advertise<std_msgs::String>("test_info", 1, true);
    pub_summary_ = nh_.advertise<std_msgs::String>("summary", 1, true);
    // markers are not latched (large); a new subscriber (rviz opened late) gets a fresh frame
    pub_markers_ = nh_.advertise<visualization_msgs::MarkerArray>(
        "markers", 2, [this](const ros::SingleSubscriberPublisher&) { markers_wanted_ = true; });

    srv_.push_back(nh_.advertiseService("generate_sample", &SimNode::generate, this));
    srv_.push_back(nh_.advertiseService("create_flaws", &SimNode::flaws, this));
    srv_.push_back(nh_.advertiseService("corrode", &SimNode::corrode, this));
    srv_.push_back(nh_.advertiseService("set_confinement", &SimNode::confine, this));
    srv_.push_back(nh_.advertiseService("start_loading", &SimNode::start_loading, this));
    srv_.push_back(nh_.advertiseService("stop_loading", &SimNode::stop_loading, this));
    srv_.push_back(nh_.advertiseService("get_summary", &SimNode::get_summary, this));
    srv_.push_back(nh_.advertiseService("save_sample", &SimNode::save, this));
    srv_.push_back(nh_.advertiseService("load_sample", &SimNode::load, this));
    srv_.push_back(nh_.advertiseService("reset", &SimNode::reset, this));
    srv_.push_back(nh_.advertiseService("measure_porosity", &SimNode::porosity, this));
    set_phase(pcc_lab::LabStatus::IDLE, "no sample: call generate_sample or load_sample");
    worker_ = std::thread([this] { work(); });
  }
  ~SimNode() {
    running_ = false;
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

 private:
  // ------------------------------------------------------------ state helpers
  void set_phase(const std::string& p, const std::string& msg, double progress = 0.0) {
    {
      std::lock_guard<std::mutex> l(status_mx_);
      phase_ = p;
      message_ = msg;
      progress_ = progress;
    }
    publish_status();
  }
  std::string phase() {
    std::lock_guard<std::mutex> l(status_mx_);
    return phase_;
  }
  void publish_status() {
    pcc_lab::LabStatus st;
    st.header.stamp = ros::Time::now();
    {
      std::lock_guard<std::mutex> l(status_mx_);
      st.phase = phase_;
      st.message = message_;
      st.progress = progress_;
      st.step = last_step_;
      st.test_id = test_id_;
      st.axial_strain = last_strain_;
      st.axial_stress = last_axial_;
      st.lateral_stress = last_lateral_;
    }
    pub_status_.publish(st);
  }
  bool busy() {
    const std::string p = phase();
    return p == pcc_lab::LabStatus::CORRODING || p == pcc_lab::LabStatus::CONFINING || p == pcc_lab::LabStatus::CONFINED ||
           p == pcc_lab::LabStatus::LOADING || p == pcc_lab::LabStatus::POST_PEAK;
  }
  bool has_sample() { return has_sample_; }  // set by the worker: no race with sim_

  /// Run `f` on the worker thread (between cycles) and wait for it; exceptions become messages.
  bool run_on_worker(const std::function<std::string()>& f, std::string& message) {
    auto task = std::make_shared<std::packaged_task<std::string()>>(f);
    auto fut = task->get_future();
    {
      std::lock_guard<std::mutex> l(q_mx_);
      tasks_.push_back([task] { (*task)(); });
    }
    cv_.notify_all();
    try {
      message = fut.get();
      return true;
    } catch (const std::exception& e) {
      message = e.what();
      return false;
    }
  }

  // ------------------------------------------------------------ services
  bool generate(pcc_lab::GenerateSample::Request& rq, pcc_lab::GenerateSample::Response& rs) {
    if (busy()) return reject(rs, "generate_sample: a test or corrosion is running (phase " + phase() + "); stop_loading or reset first");
    if (rq.width < 0 || rq.height < 0) return reject(rs, "generate_sample: width and height must be >= 0 (0 keeps the config)");
    if (rq.rmin < 0) return reject(rs, "generate_sample: rmin must be >= 0 (0 keeps the config)");
    std::string msg;
    const bool ok = run_on_worker([&]() -> std::string {
      pcc::Config c = base_;
      if (!rq.material_file.empty()) c.merge_file(rq.material_file);  // on top of the node's config
      c.output.progress = false;
      if (base_.simulation.threads) c.simulation.threads = base_.simulation.threads;
      if (rq.width > 0) c.sample.width = rq.width;
      if (rq.height > 0) c.sample.height = rq.height;
      if (rq.rmin > 0) c.sample.rmin = rq.rmin;
      if (rq.seed >= 0) c.seed = rq.seed;
      c.validate();
      set_phase(pcc_lab::LabStatus::IDLE, "genesis running");
      auto sim = std::make_unique<pcc::Simulation>(c);
      auto rep = pcc::run_genesis(*sim, [&](const std::string&, double f, const std::string& d) {
        std::lock_guard<std::mutex> l(status_mx_);
        message_ = "genesis: " + d;
        progress_ = f;
      });
      adopt(std::move(sim), c);
      rs.particles = rep.particles;
      rs.bonds = rep.bonds;
      rs.porosity = rep.porosity;
      std::ostringstream os;
      os << "sample ready: " << rep.particles << " particles, " << rep.bonds << " bonds, porosity " << rep.porosity;
      set_phase(pcc_lab::LabStatus::SAMPLE_READY, os.str());
      return os.str();
    }, msg);
    if (!ok) {
      if (has_sample_) set_phase(pcc_lab::LabStatus::SAMPLE_READY, "generate_sample failed (previous sample kept): " + msg);
      else set_phase(pcc_lab::LabStatus::IDLE, "generate_sample failed: " + msg);
    }
    rs.success = ok;
    rs.message = ok ? msg : "generate_sample failed: " + msg;
    return true;
  }

  bool flaws(pcc_lab::CreateFlaws::Request& rq, pcc_lab::CreateFlaws::Response& rs) {
    if (!has_sample()) return reject(rs, "create_flaws: no sample (generate_sample first)");
    if (busy()) return reject(rs, "create_flaws: not while a test or corrosion runs (phase " + phase() + ")");
    if (phase() == pcc_lab::LabStatus::DONE) return reject(rs, "create_flaws: the sample is already tested: generate or load a new one");
    if (rq.x0.size() != rq.y0.size() || rq.x0.size() != rq.x1.size() || rq.x0.size() != rq.y1.size())
      return reject(rs, "create_flaws: x0, y0, x1, y1 must have the same length");
    if (rq.x0.empty() && rq.layout.empty()) return reject(rs, "create_flaws: give segments or a layout name");
    if (rq.aperture < 0) return reject(rs, "create_flaws: aperture must be >= 0");
    std::string msg;
    const bool ok = run_on_worker([&]() -> std::string {
      std::vector<pcc::Flaw> f;
      if (!rq.layout.empty()) f = pcc::flaw_layout(rq.layout, *sim_);
      for (std::size_t k = 0; k < rq.x0.size(); ++k) f.push_back(pcc::Flaw::from_segment(rq.x0[k], rq.y0[k], rq.x1[k], rq.y1[k], rq.aperture));
      std::size_t removed = 0;
      try {
        removed = pcc::create_flaws(*sim_, f, flaws_);  // also against the flaws already cut
      } catch (const std::exception& e) {
        throw pcc::InputError(std::string("create_flaws failed: ") + e.what());
      }
      rs.removed_particles = removed;
      flaws_.insert(flaws_.end(), f.begin(), f.end());
      return std::to_string(f.size()) + " flaw(s), " + std::to_string(removed) + " particles removed";
    }, msg);
    rs.success = ok;
    rs.message = msg;
    return true;
  }

  bool corrode(pcc_lab::Corrode::Request& rq, pcc_lab::Corrode::Response& rs) {
    if (!has_sample()) return reject(rs, "corrode: no sample (generate_sample first)");
    if (busy()) return reject(rs, "corrode: not while a test runs (phase " + phase() + ")");
    if (phase() == pcc_lab::LabStatus::DONE) return reject(rs, "corrode: the sample is already tested: generate or load a new one");
    if (rq.days < 0) return reject(rs, "corrode: days must be >= 0 (got " + std::to_string(rq.days) + ")");
    if (corr_.solution != "air" && corr_.days > 0 && rq.solution != "air" && rq.days > 0)
      return reject(rs, "corrode: the sample is already corroded (" + corr_.solution + ", " + std::to_string(corr_.days) +
                            " d); corroding twice is not supported: generate or load the virgin sample");
    if (rq.under_load && rq.stress < 0) return reject(rs, "corrode: stress must be >= 0");
    std::string msg;
    const bool ok = run_on_worker([&]() -> std::string {
      pcc::Config c = cfg_;
      c.corrosion.solution = rq.solution;
      c.corrosion.custom_b1 = rq.b1;
      c.corrosion.custom_b2 = rq.b2;
      c.corrosion.custom_c = rq.c;
      c.corrosion.days = rq.days;
      if (rq.increments > 0) c.corrosion.increments = rq.increments;
      c.corrosion.confining_stress = rq.under_load ? rq.stress : 0.0;
      c.validate();
      pcc::kinetics_from_config(c).damage(rq.days);  // validates D_p before anything changes
      set_phase(pcc_lab::LabStatus::CORRODING, rq.solution + ", " + std::to_string(rq.days) + " d");
      sim_->update_timestep();
      auto rep = pcc::run_corrosion(*sim_, c, [&](int k, double D) {
        {
          std::lock_guard<std::mutex> l(status_mx_);
          progress_ = double(k) / c.corrosion.increments;
          message_ = "corrosion increment " + std::to_string(k) + ", D_p = " + std::to_string(D);
        }
        publish_new_cracks();
        publish_status();
      });
      publish_new_cracks();
      corr_ = rep;
      cfg_.corrosion = c.corrosion;
      rs.bond_damage = rep.bond_damage;
      rs.corrosion_cracks = rep.corrosion_cracks;
      std::string m = "corroded: D_p = " + std::to_string(rep.bond_damage) + ", " + std::to_string(rep.corrosion_cracks) +
                      " corrosion cracks";
      for (const auto& w : rep.warnings) m += "; warning: " + w;
      set_phase(pcc_lab::LabStatus::SAMPLE_READY, m);
      return m;
    }, msg);
    if (!ok) set_phase(pcc_lab::LabStatus::SAMPLE_READY, "corrode failed: " + msg);
    rs.success = ok;
    rs.message = ok ? msg : "corrode failed: " + msg;
    return true;
  }

  bool confine(pcc_lab::SetConfinement::Request& rq, pcc_lab::SetConfinement::Response& rs) {
    if (!has_sample()) return reject(rs, "set_confinement: no sample (generate_sample first)");
    if (busy()) return reject(rs, "set_confinement: a test is already running (phase " + phase() + ")");
    if (phase() == pcc_lab::LabStatus::DONE) return reject(rs, "set_confinement: the sample is already tested: generate or load a new one");
    if (!(rq.pressure >= 0) || rq.pressure > 1e9) return reject(rs, "set_confinement: pressure must be in [0, 1e9] Pa");
    std::string msg;
    const bool ok = run_on_worker([&]() -> std::string {
      cfg_.test.confining_stress = rq.pressure;
      sim_->config.test = cfg_.test;  // the summary reports the applied confinement
      sim_->update_timestep();
      test_ = std::make_unique<pcc::BiaxialTest>(*sim_, cfg_.test);
      test_->set_hold(!load_requested_);
      test_->on_sample = [this](const pcc::StressStrainSample& s) { publish_sample(s); };
      ss_seq_ = 0;
      crack_seq_ = 0;
      counts_sent_ = false;
      first_test_crack_ = sim_->cracks.size();
      published_cracks_ = sim_->cracks.size();
      t_start_ = Clock::now();
      {
        std::lock_guard<std::mutex> l(status_mx_);
        ++test_id_;
      }
      publish_info();
      set_phase(pcc_lab::LabStatus::CONFINING, "servo to " + std::to_string(rq.pressure / 1e6) + " MPa");
      return "confining to " + std::to_string(rq.pressure) + " Pa";
    }, msg);
    rs.success = ok;
    rs.message = msg;
    return true;
  }

  bool start_loading(pcc_lab::StartLoading::Request& rq, pcc_lab::StartLoading::Response& rs) {
    const std::string p = phase();
    if (p != pcc_lab::LabStatus::CONFINING && p != pcc_lab::LabStatus::CONFINED)
      return reject(rs, "start_loading: confine the sample first (set_confinement); phase is " + p);
    if (rq.strain_rate < 0 || rq.stop_peak_fraction < 0 || rq.stop_peak_fraction >= 1 || rq.max_axial_strain < 0 ||
        rq.max_axial_strain >= 0.5)
      return reject(rs, "start_loading: strain_rate >= 0, stop_peak_fraction in [0, 1), max_axial_strain in [0, 0.5)");
    std::string msg;
    const bool ok = run_on_worker([&]() -> std::string {
      if (!test_ || test_->phase() != pcc::BiaxialTest::Phase::confining) throw pcc::InputError("start_loading: loading already started");
      test_->set_loading(rq.strain_rate, rq.stop_peak_fraction, rq.max_axial_strain);
      const bool was_held = test_->holding();
      test_->release_hold();
      cv_.notify_all();
      return was_held ? "loading starts" : "loading starts once the confinement is reached";
    }, msg);
    rs.success = ok;
    rs.message = msg;
    return true;
  }

  bool stop_loading(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& rs) {
    if (!busy()) return reject(rs, "stop_loading: no test running (phase " + phase() + ")");
    std::string msg;
    const bool ok = run_on_worker([&]() -> std::string {
      test_->request_stop("operator_stop");
      test_->release_hold();  // a held test must take the cycle that stops it
      return "stop requested";
    }, msg);
    rs.success = ok;
    rs.message = msg;
    return true;
  }

  bool get_summary(pcc_lab::GetSummary::Request&, pcc_lab::GetSummary::Response& rs) {
    std::lock_guard<std::mutex> l(summary_mx_);
    if (summary_.empty()) return reject(rs, "get_summary: no finished test yet (phase " + phase() + ")");
    rs.success = true;
    rs.json = summary_;
    rs.message = "ok";
    return true;
  }

  bool save(pcc_lab::SampleFile::Request& rq, pcc_lab::SampleFile::Response& rs) {
    if (!has_sample()) return reject(rs, "save_sample: no sample");
    if (busy()) return reject(rs, "save_sample: not while a test runs (phase " + phase() + ")");
    if (rq.path.empty()) return reject(rs, "save_sample: path is empty");
    std::string msg;
    rs.success = run_on_worker([&]() -> std::string {
      try {
        pcc::save_sample(rq.path, *sim_);
      } catch (const std::exception& e) {
        throw pcc::InputError(std::string("save_sample failed: ") + e.what());
      }
      return "saved " + rq.path;
    }, msg);
    rs.message = msg;
    return true;
  }

  bool load(pcc_lab::SampleFile::Request& rq, pcc_lab::SampleFile::Response& rs) {
    if (busy()) return reject(rs, "load_sample: not while a test runs (phase " + phase() + ")");
    if (rq.path.empty()) return reject(rs, "load_sample: path is empty");
    std::string msg;
    rs.success = run_on_worker([&]() -> std::string {
      pcc::Config c = base_;
      auto sim = std::make_unique<pcc::Simulation>(c);
      pcc::Config stored = pcc::load_sample(rq.path, *sim);
      // the sample's own geometry/material, the node's run settings
      stored.simulation = base_.simulation;
      stored.output = base_.output;
      stored.test = base_.test;
      auto s2 = std::make_unique<pcc::Simulation>(stored);
      pcc::load_sample(rq.path, *s2);
      const pcc::SampleTreatment t = pcc::read_sample_treatment(rq.path);
      adopt(std::move(s2), stored);
      if (t.treated()) {  // a corroded sample reports its treatment, as through the CLI
        corr_.solution = t.solution;
        corr_.days = t.days;
        corr_.bond_damage = t.bond_damage;
        corr_.corrosion_cracks = t.corrosion_cracks;
      }
      set_phase(pcc_lab::LabStatus::SAMPLE_READY, "loaded " + rq.path);
      return "loaded " + rq.path + ": " + std::to_string(sim_->particles.size()) + " particles";
    }, msg);
    rs.message = rs.success ? msg : "load_sample failed: " + msg;
    return true;
  }

  bool reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& rs) {
    std::string msg;
    rs.success = run_on_worker([&]() -> std::string {
      test_.reset();
      sim_.reset();
      has_sample_ = false;
      flaws_.clear();
      cfg_ = base_;
      load_requested_ = false;
      corr_ = pcc::CorrosionReport{};
      {
        std::lock_guard<std::mutex> l(summary_mx_);
        summary_.clear();
      }
      set_phase(pcc_lab::LabStatus::IDLE, "reset: no sample");
      return "reset";
    }, msg);
    rs.message = msg;
    return true;
  }

  bool porosity(pcc_lab::MeasurePorosity::Request& rq, pcc_lab::MeasurePorosity::Response& rs) {
    if (!has_sample()) return reject(rs, "measure_porosity: no sample");
    if (rq.pixel_size < 0 || rq.surface_relaxivity < 0) return reject(rs, "measure_porosity: pixel_size and surface_relaxivity must be >= 0");
    std::string msg;
    rs.success = run_on_worker([&]() -> std::string {
      pcc::ProbeConfig pc;
      if (rq.pixel_size > 0) pc.pixel_size = rq.pixel_size;
      if (rq.surface_relaxivity > 0) pc.surface_relaxivity = rq.surface_relaxivity;
      auto m = pcc::measure_porosity(*sim_, pc, reference_porosity_);
      auto& o = rs.measurement;
      o.header.stamp = ros::Time::now();
      o.header.frame_id = frame_;
      o.source = "dem";
      o.solution = cfg_.corrosion.solution;
      o.days = corr_.days;
      o.porosity = m.porosity;
      o.reference_porosity = reference_porosity_;
      o.damage = m.damage_vs_reference;
      o.bond_damage = corr_.bond_damage;
      o.pore_size_edges = m.pore_size_edges;
      o.pore_size_counts = m.pore_size_counts;
      o.t2_edges = m.t2_edges;
      o.t2_amplitude = m.t2_amplitude;
      return "porosity " + std::to_string(m.porosity);
    }, msg);
    rs.message = msg;
    return true;
  }

  template <class R>
  bool reject(R& rs, const std::string& why) {
    rs.success = false;
    rs.message = why;
    ROS_WARN_STREAM("pcc_sim_node: " << why);
    return true;  // the call itself succeeded: the answer says no
  }

  void adopt(std::unique_ptr<pcc::Simulation> sim, const pcc::Config& c) {
    test_.reset();
    sim_ = std::move(sim);
    has_sample_ = true;
    cfg_ = c;
    flaws_.clear();
    load_requested_ = false;
    corr_ = pcc::CorrosionReport{};
    corr_.solution = "air";
    x_ref_ = sim_->particles.x;
    y_ref_ = sim_->particles.y;
    published_cracks_ = sim_->cracks.size();
    crack_seq_ = 0;  // crack events of a new sample count from 0 (corrosion cracks first)
    counts_sent_ = false;
    {
      std::lock_guard<std::mutex> l(summary_mx_);
      summary_.clear();
    }
    try {
      reference_porosity_ = pcc::measure_porosity(*sim_, pcc::ProbeConfig{}).porosity;
    } catch (const std::exception&) {
      reference_porosity_ = std::nan("");
    }
    publish_markers(true);
  }

  // ------------------------------------------------------------ publishing
  void publish_sample(const pcc::StressStrainSample& s) {
    pcc_lab::StressStrain m;
    m.header.stamp = ros::Time::now();
    m.header.frame_id = frame_;
    m.seq_no = ss_seq_++;
    m.step = s.step;
    m.time = s.time;
    m.axial_strain = s.axial_strain;
    m.lateral_strain = s.lateral_strain;
    m.volumetric_strain = s.volumetric_strain;
    m.axial_stress = s.axial_stress;
    m.lateral_stress = s.lateral_stress;
    m.deviatoric_stress = s.deviatoric_stress;
    m.tensile_cracks = s.tensile_cracks;
    m.shear_cracks = s.shear_cracks;
    pub_ss_.publish(m);
    std::lock_guard<std::mutex> l(status_mx_);
    last_strain_ = s.axial_strain;
    last_axial_ = s.axial_stress;
    last_lateral_ = s.lateral_stress;
    last_step_ = s.step;
  }

  void publish_new_cracks() {
    if (!sim_) return;
    for (; published_cracks_ < sim_->cracks.size(); ++published_cracks_) {
      const auto& e = sim_->cracks[published_cracks_];
      pcc_lab::CrackEvent m;
      m.header.stamp = ros::Time::now();
      m.header.frame_id = frame_;
      m.seq_no = crack_seq_++;
      m.step = e.step;
      m.time = e.time;
      m.axial_strain = e.axial_strain;
      m.axial_stress = e.axial_stress;
      m.x = e.x;
      m.y = e.y;
      m.orientation = e.orientation;
      m.size = e.size;
      m.mode = static_cast<uint8_t>(e.mode);
      m.cause = static_cast<uint8_t>(e.cause);
      m.bond_id = e.bond;
      pub_crack_.publish(m);
    }
    if (sim_->cracks.size() == counted_cracks_ && counts_sent_) return;  // only when something changed
    counted_cracks_ = sim_->cracks.size();
    counts_sent_ = true;
    pcc_lab::CrackCounts c;
    c.header.stamp = ros::Time::now();
    for (std::size_t k = 0; k < sim_->cracks.size(); ++k) {
      const auto& e = sim_->cracks[k];
      if (e.cause == pcc::CrackCause::corrosion) ++c.corrosion;
      else if (k >= first_test_crack_ && e.mode == pcc::CrackMode::tensile) ++c.tensile;
      else if (k >= first_test_crack_ && e.mode == pcc::CrackMode::shear) ++c.shear;
    }
    c.total = sim_->cracks.size();
    c.bonds = sim_->bonds.size();
    c.intact_bonds = sim_->bonds.count_intact();
    pub_counts_.publish(c);
  }

  void publish_info() {
    nlohmann::ordered_json j;
    j["program"] = "pcc_lab";
    j["version"] = pcc::version();
    j["seed"] = cfg_.seed;
    j["config"] = cfg_.to_yaml();
    j["test_id"] = test_id_;
    j["solution"] = corr_.solution.empty() ? "air" : corr_.solution;
    j["days"] = corr_.days;
    j["bond_damage"] = corr_.bond_damage;
    j["confining_stress"] = cfg_.test.confining_stress;
    j["particles"] = sim_->particles.size();
    j["bonds"] = sim_->bonds.size();
    j["flaws"] = flaws_.size();
    std_msgs::String m;
    m.data = j.dump();
    pub_info_.publish(m);
  }

  void finish_test() {
    auto s = test_->summarize();
    const double wall = std::chrono::duration<double>(Clock::now() - t_start_).count();
    auto j = pcc::summary_json(*sim_, s, wall);
    j["solution"] = corr_.solution.empty() ? "air" : corr_.solution;
    j["days"] = corr_.days;
    j["bond_damage"] = corr_.bond_damage;
    j["corrosion_cracks"] = corr_.corrosion_cracks;
    j["warnings"] = corr_.warnings;
    pcc::add_crack_analysis(j, *sim_, *test_, flaws_);  // the same analysis keys as the CLI
    j["test_id"] = test_id_;
    {
      std::lock_guard<std::mutex> l(summary_mx_);
      summary_ = j.dump();
    }
    std_msgs::String m;
    m.data = j.dump();
    pub_summary_.publish(m);
    publish_markers(true);
    set_phase(pcc_lab::LabStatus::DONE, "test done: " + s.stop_reason, 1.0);
  }

  // ------------------------------------------------------------ markers (throttled)
  void publish_markers(bool force) {
    if (!sim_ || pub_markers_.getNumSubscribers() == 0) return;
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - last_markers_).count() < marker_period_) return;
    last_markers_ = now;
    visualization_msgs::MarkerArray arr;
    const auto& P = sim_->particles;
    const ros::Time stamp = ros::Time::now();
    auto base = [&](const std::string& ns, int id, int type) {
      visualization_msgs::Marker m;
      m.header.frame_id = frame_;
      m.header.stamp = stamp;
      m.ns = ns;
      m.id = id;
      m.type = type;
      m.action = visualization_msgs::Marker::ADD;
      m.pose.orientation.w = 1.0;
      return m;
    };
    // particles: SPHERE_LIST markers share one scale, so radii go in 4 bins (one marker each)
    double rmin = 1e30, rmax = 0;
    for (double R : P.r) { rmin = std::min(rmin, R); rmax = std::max(rmax, R); }
    const double zb = 1.1 * rmax, zc = 1.2 * rmax, zf = 1.3 * rmax;  // above the spheres' tops
    const int bins = 4;
    std::vector<double> field(P.size(), 0.0);
    double fmax = 1e-30;
    for (std::size_t k = 0; k < P.size(); ++k) {
      if (color_field_ == "displacement" && k < x_ref_.size()) field[k] = std::hypot(P.x[k] - x_ref_[k], P.y[k] - y_ref_[k]);
      fmax = std::max(fmax, field[k]);
    }
    if (color_field_ != "displacement") {
      // stress: mean |Fn|/A of a particle's bonds; damage: broken fraction of its bonds
      std::vector<double> sum(P.size(), 0.0), cnt(P.size(), 0.0);
      for (std::size_t b = 0; b < sim_->bonds.size(); ++b) {
        double v = color_field_ == "stress" ? (sim_->bonds.intact[b] ? std::fabs(sim_->bonds.fn[b]) / sim_->bonds.area[b] : 0.0)
                                            : (sim_->bonds.intact[b] ? sim_->bonds.damage[b] : 1.0);
        for (int e : {sim_->bonds.i[b], sim_->bonds.j[b]}) { sum[e] += v; cnt[e] += 1; }
      }
      fmax = 1e-30;
      for (std::size_t k = 0; k < P.size(); ++k) {
        field[k] = cnt[k] > 0 ? sum[k] / cnt[k] : 0.0;
        fmax = std::max(fmax, field[k]);
      }
      if (color_field_ == "damage") fmax = 1.0;
    }
    for (int b = 0; b < bins; ++b) {
      auto m = base("particles", b, visualization_msgs::Marker::SPHERE_LIST);
      const double lo = rmin + (rmax - rmin) * b / bins, hi = rmin + (rmax - rmin) * (b + 1) / bins;
      const double d = 2 * 0.5 * (lo + hi);
      m.scale.x = m.scale.y = m.scale.z = d;
      for (std::size_t k = 0; k < P.size(); ++k) {
        const int bk = rmax > rmin ? std::min(bins - 1, static_cast<int>((P.r[k] - rmin) / (rmax - rmin) * bins)) : 0;
        if (bk != b) continue;
        geometry_msgs::Point p;
        p.x = P.x[k];
        p.y = P.y[k];
        m.points.push_back(p);
        std_msgs::ColorRGBA c;
        const double f = std::min(1.0, field[k] / fmax);
        c.r = 0.55 + 0.45 * f;
        c.g = 0.55 + 0.1 * f;
        c.b = 0.6 - 0.5 * f;
        c.a = 1.0;
        m.colors.push_back(c);
      }
      arr.markers.push_back(m);
    }
    // bonds coloured by damage (green intact -> orange corroded)
    {
      auto m = base("bonds", 0, visualization_msgs::Marker::LINE_LIST);
      m.scale.x = 0.3 * rmin;
      for (std::size_t b = 0; b < sim_->bonds.size(); ++b) {
        if (!sim_->bonds.intact[b]) continue;
        geometry_msgs::Point p, q;
        p.x = P.x[sim_->bonds.i[b]]; p.y = P.y[sim_->bonds.i[b]]; p.z = zb;
        q.x = P.x[sim_->bonds.j[b]]; q.y = P.y[sim_->bonds.j[b]]; q.z = zb;
        std_msgs::ColorRGBA c;
        const double D = sim_->bonds.damage[b];
        c.r = 0.2 + 0.8 * D; c.g = 0.7 - 0.3 * D; c.b = 0.2; c.a = 0.6;
        m.points.push_back(p); m.points.push_back(q);
        m.colors.push_back(c); m.colors.push_back(c);
      }
      arr.markers.push_back(m);
    }
    // cracks: tensile red, shear black (as in the paper's figures)
    {
      auto m = base("cracks", 0, visualization_msgs::Marker::LINE_LIST);
      m.scale.x = 0.4 * rmin;
      for (const auto& e : sim_->cracks) {
        geometry_msgs::Point p, q;
        const double dx = 0.5 * e.size * std::cos(e.orientation), dy = 0.5 * e.size * std::sin(e.orientation);
        p.x = e.x - dx; p.y = e.y - dy; p.z = zc;
        q.x = e.x + dx; q.y = e.y + dy; q.z = zc;
        std_msgs::ColorRGBA c;
        c.a = 1.0;
        if (e.mode == pcc::CrackMode::tensile) c.r = 1.0;
        m.points.push_back(p); m.points.push_back(q);
        m.colors.push_back(c); m.colors.push_back(c);
      }
      if (m.points.empty()) m.action = visualization_msgs::Marker::DELETE;
      arr.markers.push_back(m);
    }
    // walls and flaws
    {
      auto m = base("walls", 0, visualization_msgs::Marker::LINE_STRIP);
      m.scale.x = 0.5 * rmin;
      m.color.r = m.color.g = m.color.b = 0.2;
      m.color.a = 1.0;
      const double x0 = sim_->walls[pcc::kLeft].pos, x1 = sim_->walls[pcc::kRight].pos;
      const double y0 = sim_->walls[pcc::kBottom].pos, y1 = sim_->walls[pcc::kTop].pos;
      for (auto xy : std::vector<std::pair<double, double>>{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}}) {
        geometry_msgs::Point p;
        p.x = xy.first;
        p.y = xy.second;
        m.points.push_back(p);
      }
      arr.markers.push_back(m);
      auto f = base("flaws", 0, visualization_msgs::Marker::LINE_LIST);
      f.scale.x = 0.6 * rmin;
      f.color.b = 1.0;
      f.color.a = 1.0;
      for (const auto& fl : flaws_) {
        geometry_msgs::Point p, q;
        fl.endpoints(p.x, p.y, q.x, q.y);
        p.z = q.z = zf;
        f.points.push_back(p);
        f.points.push_back(q);
      }
      if (f.points.empty()) f.action = visualization_msgs::Marker::DELETE;
      arr.markers.push_back(f);
    }
    pub_markers_.publish(arr);
  }

  // ------------------------------------------------------------ worker
  void work() {
    auto last_status = Clock::now();
    while (running_ && ros::ok()) {
      std::function<void()> task;
      {
        std::unique_lock<std::mutex> l(q_mx_);
        if (tasks_.empty() && !(test_ && running_test() && !test_->holding()))
          cv_.wait_for(l, std::chrono::milliseconds(50));
        if (!tasks_.empty()) {
          task = std::move(tasks_.front());
          tasks_.pop_front();
        }
      }
      if (task) {
        task();
        continue;
      }
      if (test_ && running_test() && !test_->holding()) {
        try {
          step_test();
        } catch (const std::exception& e) {
          test_.reset();
          set_phase(pcc_lab::LabStatus::ERROR, std::string("simulation error: ") + e.what());
        }
      }
      if (markers_wanted_.exchange(false)) publish_markers(true);
      if (test_ && test_->holding() && phase() == pcc_lab::LabStatus::CONFINING)
        set_phase(pcc_lab::LabStatus::CONFINED, "confined: call start_loading");
      if (std::chrono::duration<double>(Clock::now() - last_status).count() > status_period_) {
        last_status = Clock::now();
        publish_status();
      }
    }
  }
  bool running_test() {
    const std::string p = phase();
    return p == pcc_lab::LabStatus::CONFINING || p == pcc_lab::LabStatus::CONFINED || p == pcc_lab::LabStatus::LOADING ||
           p == pcc_lab::LabStatus::POST_PEAK;
  }
  void step_test() {
    bool more = true;
    for (int k = 0; k < 100 && more; ++k) {
      if (test_->holding()) break;
      more = test_->advance();
    }
    publish_new_cracks();
    const auto cur = test_->current();
    {
      std::lock_guard<std::mutex> l(status_mx_);
      last_step_ = cur.step;
      last_axial_ = cur.axial_stress;
      last_lateral_ = cur.lateral_stress;
      if (test_->phase() == pcc::BiaxialTest::Phase::loading) {
        last_strain_ = cur.axial_strain;
        const double peak = test_->peak_axial_stress();
        phase_ = (peak > 0 && cur.axial_stress < 0.95 * peak) ? pcc_lab::LabStatus::POST_PEAK : pcc_lab::LabStatus::LOADING;
        progress_ = std::min(1.0, cur.axial_strain / test_->test_config().max_axial_strain);
        message_ = "axial " + std::to_string(cur.axial_stress / 1e6) + " MPa";
      } else if (test_->holding()) {
        phase_ = pcc_lab::LabStatus::CONFINED;
        message_ = "confined: call start_loading";
      }
    }
    publish_markers(false);
    if (!more) finish_test();
  }

  ros::NodeHandle nh_, pnh_;
  ros::Publisher pub_ss_, pub_crack_, pub_counts_, pub_status_, pub_info_, pub_summary_, pub_markers_;
  std::vector<ros::ServiceServer> srv_;
  pcc::Config base_, cfg_;
  std::unique_ptr<pcc::Simulation> sim_;
  std::unique_ptr<pcc::BiaxialTest> test_;
  std::vector<pcc::Flaw> flaws_;
  pcc::CorrosionReport corr_;
  std::vector<double> x_ref_, y_ref_;
  double reference_porosity_ = std::nan("");
  bool load_requested_ = false;
  std::string frame_, color_field_;
  double marker_period_ = 0.5, status_period_ = 0.2;
  std::mutex status_mx_, q_mx_, summary_mx_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> tasks_;
  std::string phase_, message_, summary_;
  double progress_ = 0, last_strain_ = 0, last_axial_ = 0, last_lateral_ = 0;
  std::int64_t last_step_ = 0;
  std::uint64_t test_id_ = 0, ss_seq_ = 0, crack_seq_ = 0;
  std::size_t published_cracks_ = 0, first_test_crack_ = 0, counted_cracks_ = 0;
  bool counts_sent_ = false;
  Clock::time_point t_start_, last_markers_;
  std::atomic<bool> running_{true};
  std::atomic<bool> markers_wanted_{false};
  std::atomic<bool> has_sample_{false};
  std::thread worker_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "pcc_sim_node");
  try {
    ros::AsyncSpinner spinner(2);
    spinner.start();
    SimNode node;
    ros::waitForShutdown();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcc_sim_node: error: %s\n", e.what());
    ROS_FATAL_STREAM("pcc_sim_node: " << e.what());
    return 2;
  }
  return 0;
}
