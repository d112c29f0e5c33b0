// pcc_sim_node: the simulation node of the virtual lab, a thin ROS adapter over pcc::Lab (lab.hpp): services
// become Lab calls on one worker thread, the Lab's state becomes topics. The procedure, its preconditions
// and the summary live in the Lab, so the same config and seed give the same numbers as `pcc_lab biaxial`.
#include <ros/ros.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <sys/statvfs.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <geometry_msgs/TransformStamped.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_msgs/TFMessage.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "lab_actions.hpp"
#include "lab_msgs.hpp"
#include "pcc_lab/CorrodeAction.h"
#include "pcc_lab/VisualisationConfig.h"
#include "pcc_lab/CreepTestAction.h"
#include "pcc_lab/GenerateSampleAction.h"
#include "pcc_lab/RunTestAction.h"
#include "pcc_lab/base/progress.hpp"
#include "pcc_lab/Corrode.h"
#include "pcc_lab/CreateFlaws.h"
#include "pcc_lab/CreepTest.h"
#include "pcc_lab/GenerateSample.h"
#include "pcc_lab/GetSummary.h"
#include "pcc_lab/LabStatus.h"
#include "pcc_lab/MeasurePorosity.h"
#include "pcc_lab/SampleFile.h"
#include "pcc_lab/SetConfinement.h"
#include "pcc_lab/SetTestType.h"
#include "pcc_lab/StartLoading.h"
#include "pcc_lab/base/paths.hpp"
#include "pcc_lab/base/version.hpp"
#include "pcc_lab/jobs/lab.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using pcc::LabAction;
using pcc::LabPhase;
using S = pcc_lab::LabStatus;

class SimNode {
 public:
  SimNode() : pnh_("~"), base_(pcc_ros::node_config(pnh_)), lab_(base_) {
    test_type_ = base_.test.type;  // lab_status.test_type until a sample or set_test_type changes it
    pnh_.param<std::string>("frame_id", frame_, "sample");
    pnh_.param<std::string>("parent_frame", parent_frame_, "map");
    bool sim_clock = false;
    pnh_.param("use_sim_clock", sim_clock, false);
    pcc_ros::use_sim_clock(sim_clock);
    pnh_.param("marker_period", marker_period_, 0.5);
    pnh_.param<std::string>("color_field", color_field_, "displacement");
    pnh_.param("status_period", status_period_, 0.2);
    read_dirs_ = pcc_ros::lab_folders(pnh_, files_dir_);  // files_dir_ first: save_sample writes only there
    advertise();
    serve_sample_services();
    serve_test_services();
    serve_copies();
    serve_actions();
    setup_diagnostics();
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<pcc_lab::VisualisationConfig>>(reconfigure_mx_, pnh_);
    {
      pcc_lab::VisualisationConfig now;  // the parameters given at start-up are the server's first values
      now.color_field = color_field_;
      now.marker_period = marker_period_;
      reconfigure_->updateConfig(now);
    }
    reconfigure_->setCallback([this](pcc_lab::VisualisationConfig& c, std::uint32_t) {
      {
        std::lock_guard<std::mutex> l(mx_);
        if (c.color_field != "displacement" && c.color_field != "stress" && c.color_field != "damage") {
          ROS_WARN_STREAM("pcc_sim_node: color_field '" << c.color_field << "' is not displacement, stress or damage: kept " << color_field_);
          c.color_field = color_field_;  // the server answers with the value kept
        }
        color_field_ = c.color_field;
        marker_period_ = c.marker_period;
      }
      markers_wanted_ = true;  // the next frame in the new colours
    });
    status("no sample: call generate_sample or load_sample");
    warn_omp_policy();
    worker_ = std::thread([this] { work(); });
  }

 private:
  /// The topics (REP 103: SI units) and the lab's callbacks that feed them.
  void advertise() {
    pub_ss_ = nh_.advertise<pcc_lab::StressStrain>("stress_strain", 1000);
    pub_crack_ = nh_.advertise<pcc_lab::CrackEventArray>("cracks", 1000);
    pub_counts_ = nh_.advertise<pcc_lab::CrackCounts>("crack_counts", 10);
    pub_status_ = nh_.advertise<pcc_lab::LabStatus>("lab_status", 10, true);
    pub_info_ = nh_.advertise<std_msgs::String>("test_info", 1, true);
    pub_summary_ = nh_.advertise<std_msgs::String>("summary", 1, true);
    pub_typed_summary_ = nh_.advertise<pcc_lab::TestSummary>("test_summary", 1, true);
    pub_typed_info_ = nh_.advertise<pcc_lab::TestInfo>("test_info_typed", 1, true);
    pub_creep_ = nh_.advertise<pcc_lab::CreepSample>("creep", 1000);
    publish_static_tf();
    if (pcc_ros::sim_clock()) pub_clock_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    // markers are not latched (large); a new subscriber (rviz opened late) gets a fresh frame
    pub_markers_ = nh_.advertise<visualization_msgs::MarkerArray>(
        "markers", 2, [this](const ros::SingleSubscriberPublisher&) { markers_wanted_ = true; });
    lab_.progress = [this](const pcc::AppStatus& s) {
      if (s.phase != "done") status(s.phase + ": " + s.detail, s.fraction, s.force);  // the end: step_test() reports it
      // a long task (genesis, corrosion, a creep hold) blocks the worker's loop: /clock and /diagnostics go on here
      tick_sim_clock();
      diag_.update();
    };
    lab_.on_sample = [this](const pcc::StressStrainSample& s) { publish_sample(s); };
    lab_.interrupt = [this] { publish_new_cracks(); };
    lab_.on_creep_sample = [this](const pcc::CreepSample& s) {
      pub_creep_.publish(pcc_ros::to_msg(s, creep_seq_++, frame_));
      std::lock_guard<std::mutex> l(mx_);
      simulated_days_ = s.days;
    };
  }

  /// The sample services: generate_sample, load_sample, create_flaws, corrode.
  void serve_sample_services() {
    serve<pcc_lab::GenerateSample>("generate_sample", LabAction::generate, [this](auto& rq, auto& rs) {
      pcc::Config c = pcc_ros::sample_config(base_, rq, read_dirs_);
      const auto rep = lab_.generate(c);
      rs.particles = rep.particles;
      rs.bonds = rep.bonds;
      rs.porosity = rep.porosity;
      return new_sample("sample ready: " + std::to_string(rep.particles) + " particles, " + std::to_string(rep.bonds) +
                        " bonds, porosity " + std::to_string(rep.porosity));
    });
    serve<pcc_lab::SampleFile>("load_sample", LabAction::load, [this](auto& rq, auto&) {
      if (rq.path.empty()) throw pcc::InputError("path is empty");
      lab_.load(pcc::path_inside(read_dirs_, rq.path, "load_sample: path"));
      return new_sample("loaded " + rq.path + ": " + std::to_string(lab_.sim().particles.size()) + " particles");
    });
    serve<pcc_lab::CreateFlaws>("create_flaws", LabAction::cut_flaws, [this](auto& rq, auto& rs) {
      if (rq.x0.size() != rq.y0.size() || rq.x0.size() != rq.x1.size() || rq.x0.size() != rq.y1.size())
        throw pcc::InputError("x0, y0, x1, y1 must have the same length");
      if (!(rq.aperture >= 0)) throw pcc::InputError("aperture must be >= 0");
      std::vector<pcc::Flaw> f;
      for (std::size_t k = 0; k < rq.x0.size(); ++k) f.push_back(pcc::Flaw::from_segment(rq.x0[k], rq.y0[k], rq.x1[k], rq.y1[k], rq.aperture));
      const std::size_t n0 = lab_.record().flaws.size();
      rs.removed_particles = lab_.cut_flaws(rq.layout, f);
      publish_markers(true);
      return std::to_string(lab_.record().flaws.size() - n0) + " flaw(s), " + std::to_string(rs.removed_particles) + " particles removed";
    });
    serve<pcc_lab::Corrode>("corrode", LabAction::corrode, [this](auto& rq, auto& rs) {
      if (rq.under_load && !(rq.stress >= 0)) throw pcc::InputError("stress must be >= 0");
      const auto cc = pcc_ros::corrosion_config(lab_.config().corrosion, rq);
      creep_seq_ = 0;
      const auto rep = lab_.corrode(cc);
      publish_new_cracks();
      rs.bond_damage = rep.bond_damage;
      rs.corrosion_cracks = rep.corrosion_cracks;
      rs.time_to_failure_days = rep.time_to_failure_days;
      rs.creep_strain = rep.creep_strain;
      for (std::size_t k = 0; k < lab_.corrosion_record().size(); ++k)  // the strain against time, on `creep`
        lab_.on_creep_sample(lab_.corrosion_record()[k]);
      std::string m = "corroded: D_p = " + std::to_string(rep.bond_damage) + ", " + std::to_string(rep.corrosion_cracks) + " corrosion cracks";
      for (const auto& w : rep.warnings) m += "; warning: " + w;
      return status(m);
    });
  }

  /// The test services: set_confinement, start_loading, stop_loading, measure_porosity, save_sample.
  void serve_test_services() {
    serve<pcc_lab::SetConfinement>("set_confinement", LabAction::confine, [this](auto& rq, auto&) {
      // the request's one field is the confining stress [Pa] (named `pressure` in the service since round 1: a
      // second, renamed field would break every positional call)
      const double stress = rq.pressure;
      lab_.confine(stress);
      ss_seq_ = 0;
      crack_seq_ = 0;
      counts_sent_ = false;
      first_test_crack_ = published_cracks_ = lab_.sim().cracks.size();
      ++test_id_;
      publish_info();
      return status("confining to " + std::to_string(stress) + " Pa");
    });
    serve<pcc_lab::SetTestType>("set_test_type", LabAction::set_test_type, [this](auto& rq, auto&) {
      lab_.set_test_type(rq.test_type);
      set_test_type_shown(rq.test_type);
      return status("test type " + rq.test_type);
    });
    serve<pcc_lab::StartLoading>("start_loading", LabAction::start_loading, [this](auto& rq, auto&) {
      const bool held = lab_.holding();
      lab_.start_loading(rq.strain_rate, rq.stop_peak_fraction, rq.max_axial_strain);
      return std::string(held ? "loading starts" : "loading starts once the confinement is reached");
    });
    serve<std_srvs::Trigger>("stop_loading", LabAction::stop, [this](auto&, auto&) {
      lab_.stop("operator_stop");
      return std::string("stop requested");
    });
    serve<pcc_lab::MeasurePorosity>("measure_porosity", LabAction::measure_porosity, [this](auto& rq, auto& rs) {
      if (!(rq.pixel_size >= 0) || !(rq.surface_relaxivity >= 0)) throw pcc::InputError("pixel_size and surface_relaxivity must be >= 0");
      pcc::ProbeConfig pc = pcc::probe_config(lab_.config());  // exposed faces, profile bins, map cells
      if (rq.pixel_size > 0) pc.pixel_size = rq.pixel_size;
      if (rq.surface_relaxivity > 0) pc.surface_relaxivity = rq.surface_relaxivity;
      const auto m = lab_.measure_porosity(pc);
      rs.measurement = pcc_ros::to_msg(m, lab_.record(), frame_);
      return "porosity " + std::to_string(m.porosity);
    });
    serve<pcc_lab::CreepTest>("creep_test", LabAction::creep, [this](auto& rq, auto& rs) {
      if (!std::isfinite(rq.stress_ratio) || !std::isfinite(rq.max_days) || !std::isfinite(rq.peak_deviatoric_stress))
        throw pcc::InputError("stress_ratio, max_days and peak_deviatoric_stress must be finite numbers");
      const double days = rq.max_days > 0 ? rq.max_days : lab_.config().creep.max_days;
      creep_seq_ = 0;
      counts_sent_ = false;
      first_test_crack_ = published_cracks_ = lab_.sim().cracks.size();
      ++test_id_;
      publish_info();  // the data logger opens the test's file (its /creep table takes the rows)
      const auto s = lab_.creep(rq.stress_ratio, rq.peak_deviatoric_stress, rq.solution.empty() ? "air" : rq.solution, days);
      publish_new_cracks();
      rs.failed = s.failed;
      rs.time_to_failure_days = s.time_to_failure_days;
      rs.days = s.days;
      rs.json = lab_.summary().dump();
      set_summary(rs.json);
      std_msgs::String sm;
      sm.data = rs.json;
      pub_summary_.publish(sm);
      return status(std::string(s.failed ? "creep: failed after " : "creep: held for ") + std::to_string(s.failed ? s.time_to_failure_days : s.days) +
                    " d (" + s.stop_reason + ")");
    });
    serve<pcc_lab::SampleFile>("save_sample", LabAction::save, [this](auto& rq, auto&) {
      if (rq.path.empty()) throw pcc::InputError("path is empty");
      const std::string path = pcc::path_inside({files_dir_}, rq.path, "save_sample: path");
      lab_.save(path);
      return "saved " + path;
    });
  }

  /// The services answered at once from copies (get_summary) or that cancel first (reset).
  void serve_copies() {
    // answered by the service thread: the summary is a copy, never waits for the worker
    srv_.push_back(nh_.advertiseService<pcc_lab::GetSummary::Request, pcc_lab::GetSummary::Response>(
        "get_summary", [this](auto&, auto& rs) {
          std::lock_guard<std::mutex> l(mx_);
          rs.success = !summary_.empty();
          rs.json = summary_;
          if (rs.success) {
            try {  // typed as on test_summary (issue 31); the JSON stays for tools
              rs.summary = pcc_ros::summary_msg(nlohmann::ordered_json::parse(summary_), frame_);
            } catch (const std::exception&) {
            }
          }
          rs.message = rs.success ? "ok" : std::string("get_summary: no finished test yet (phase ") + pcc::phase_name(lab_.phase()) + ")";
          return true;
        }));
    srv_.push_back(nh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        "reset", [this](auto&, auto& rs) {
          lab_.cancel();  // a genesis or corrosion in progress stops at its next progress point
          rs.success = tasks_.run([this] {
            lab_.reset();
            set_summary("");
            return status("reset: no sample");
          }, rs.message);
          return true;
        }));
  }

  /// The long phases as actions (lab_actions.hpp): each runs the service of the same name with feedback and
  /// a cancel; run_test_action runs a whole loading test.
  void serve_actions() {
    pcc_ros::ActionHooks hooks{[this] {
                                 std::lock_guard<std::mutex> l(mx_);
                                 return last_status_;
                               },
                               [this] { lab_.cancel(); }};
    using namespace pcc_lab;
    gen_action_ = std::make_unique<pcc_ros::ServiceAction<GenerateSampleAction, GenerateSample>>(
        nh_, "generate_sample_action", "generate_sample", hooks,
        [](const GenerateSampleGoal& g, GenerateSample::Request& rq) {
          rq.width = g.width; rq.height = g.height; rq.rmin = g.rmin; rq.seed = g.seed;
          rq.material_file = g.material_file; rq.shape = g.shape; rq.diameter = g.diameter;
        },
        [](const GenerateSample::Response& rs, GenerateSampleResult& r) {
          r.success = rs.success; r.message = rs.message; r.particles = rs.particles; r.bonds = rs.bonds; r.porosity = rs.porosity;
        });
    corrode_action_ = std::make_unique<pcc_ros::ServiceAction<CorrodeAction, Corrode>>(
        nh_, "corrode_action", "corrode", hooks,
        [](const CorrodeGoal& g, Corrode::Request& rq) {
          rq.solution = g.solution; rq.b1 = g.b1; rq.b2 = g.b2; rq.c = g.c; rq.days = g.days; rq.increments = g.increments;
          rq.under_load = g.under_load; rq.stress = g.stress; rq.model = g.model; rq.exposed_faces = g.exposed_faces;
          rq.axial_stress = g.axial_stress;
        },
        [](const Corrode::Response& rs, CorrodeResult& r) {
          r.success = rs.success; r.message = rs.message; r.bond_damage = rs.bond_damage; r.corrosion_cracks = rs.corrosion_cracks;
          r.time_to_failure_days = rs.time_to_failure_days; r.creep_strain = rs.creep_strain;
        });
    creep_action_ = std::make_unique<pcc_ros::ServiceAction<CreepTestAction, CreepTest>>(
        nh_, "creep_test_action", "creep_test", hooks,
        [](const CreepTestGoal& g, CreepTest::Request& rq) {
          rq.stress_ratio = g.stress_ratio; rq.solution = g.solution; rq.max_days = g.max_days;
          rq.peak_deviatoric_stress = g.peak_deviatoric_stress;
        },
        [](const CreepTest::Response& rs, CreepTestResult& r) {
          r.success = rs.success; r.message = rs.message; r.failed = rs.failed; r.time_to_failure_days = rs.time_to_failure_days;
          r.days = rs.days; r.json = rs.json;
        },
        [](CreepTestFeedback& fb, const LabStatus& s) { fb.simulated_days = s.simulated_days; });
    test_action_ = std::make_unique<RunTestServer>(
        nh_, "run_test_action", hooks, [this] { return static_cast<std::uint32_t>(test_id_.load()); },
        [](const std::string& json, RunTestResult& r) {
          try {
            const auto j = nlohmann::json::parse(json);
            r.peak_axial_stress = j.value("peak_axial_stress_mpa", 0.0) * 1e6;
            r.stop_reason = j.value("stop_reason", std::string());
          } catch (const std::exception&) {
          }
        });
  }

  /// /diagnostics (diagnostic_updater, issue 31): the lab's phase, progress, step rate [cycles/s] and
  /// worker queue depth; the free space of files_dir (a warning below 1 GB, an error below 100 MB).
  void setup_diagnostics() {
    diag_.setHardwareID("pcc_lab " + ros::this_node::getNamespace());
    diag_.add("lab", [this](diagnostic_updater::DiagnosticStatusWrapper& st) {
      pcc_lab::LabStatus s;
      {
        std::lock_guard<std::mutex> l(mx_);
        s = last_status_;
      }
      const auto now = Clock::now();
      const double dt = std::chrono::duration<double>(now - diag_t_).count();
      const double rate = dt > 0 && s.step >= diag_step_ ? static_cast<double>(s.step - diag_step_) / dt : 0.0;
      diag_t_ = now;
      diag_step_ = s.step;
      const bool bad = s.phase == pcc_lab::LabStatus::ERROR;
      st.summary(bad ? diagnostic_msgs::DiagnosticStatus::ERROR : diagnostic_msgs::DiagnosticStatus::OK,
                 bad ? "error: " + s.message : s.phase);
      st.add("phase", s.phase);
      st.add("progress", s.progress);
      st.add("test_id", s.test_id);
      st.add("step", s.step);
      st.add("step_rate_per_s", rate);
      st.add("queue_depth", tasks_.depth());
      st.add("message", s.message);
    });
    diag_.add("disk", [this](diagnostic_updater::DiagnosticStatusWrapper& st) {
      struct statvfs v {};
      if (::statvfs(files_dir_.c_str(), &v) != 0) {
        st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "files_dir " + files_dir_ + " not found");
        return;
      }
      const double free_b = static_cast<double>(v.f_bavail) * static_cast<double>(v.f_frsize);
      const auto level = free_b < 1e8 ? diagnostic_msgs::DiagnosticStatus::ERROR
                         : free_b < 1e9 ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
      st.summary(level, level == diagnostic_msgs::DiagnosticStatus::OK ? "ok" : "little free space in files_dir");
      st.add("files_dir", files_dir_);
      st.add("free_bytes", free_b);
    });
  }

  void warn_omp_policy() {
    // OpenMP threads that spin at a barrier (libgomp's default) lose whole scheduler time slices when the
    // node's cores are shared with other processes: lab.launch sets OMP_WAIT_POLICY=PASSIVE (docs/ros.md)
    const char* policy = std::getenv("OMP_WAIT_POLICY");
    const int threads = base_.simulation.threads;
    if (!policy && threads != 1)
      ROS_WARN("OMP_WAIT_POLICY is not set: OpenMP threads spin at barriers; if other processes use these cores, "
               "a test can run tens of times slower (set OMP_WAIT_POLICY=PASSIVE, as lab.launch does, or ~threads 1)");
    ROS_INFO("pcc_sim_node: %d OpenMP threads (0 = all cores), OMP_WAIT_POLICY %s", threads, policy ? policy : "unset");
  }

 public:
  ~SimNode() {
    running_ = false;
    tasks_.wake();
    if (worker_.joinable()) worker_.join();
  }

 private:
  /// A service: the Lab's precondition is checked at once on the service thread (an answer within a
  /// moment in any phase), then `f` runs on the worker between cycles; an exception is the answer's message.
  template <class Srv, class F>
  void serve(const std::string& name, LabAction action, F f) {
    srv_.push_back(nh_.advertiseService<typename Srv::Request, typename Srv::Response>(
        name, [this, name, action, f](typename Srv::Request& rq, typename Srv::Response& rs) {
          try {
            lab_.require(action);
          } catch (const std::exception& e) {
            return reject(rs, e.what());
          }
          if (action == LabAction::stop && (lab_.phase() == LabPhase::genesis || lab_.phase() == LabPhase::corroding)) {
            lab_.cancel();  // the worker is inside the long action: cancel it from here
            rs.success = true;
            rs.message = "cancel requested";
            return true;
          }
          std::string msg;
          rs.success = tasks_.run([&] { return f(rq, rs); }, msg);
          rs.message = rs.success ? msg : name + " failed: " + msg;
          if (rs.success && stale_failure()) status(msg);  // never an older failure after a success (issue 31)
          if (!rs.success) {
            ROS_WARN_STREAM("pcc_sim_node: " << rs.message);
            status(rs.message);
          }
          return true;
        }));
  }
  /// The sample frame in the TF tree: parent_frame -> frame_id, the identity, latched on /tf_static (what
  /// tf2_ros' static broadcaster sends), so rviz resolves every message's frame (issue 31).
  void publish_static_tf() {
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time::now();
    t.header.frame_id = parent_frame_;
    t.child_frame_id = frame_;
    t.transform.rotation.w = 1.0;
    tf2_msgs::TFMessage m;
    m.transforms.push_back(t);
    pub_tf_ = nh_.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    pub_tf_.publish(m);
  }
  /// Under ~use_sim_clock: the simulated time of the sample now, on /clock and in every stamp.
  void tick_sim_clock() {
    if (!pcc_ros::sim_clock() || !lab_.has_sample()) return;
    pcc_ros::set_sim_time(lab_.sim().time + 86400.0 * simulated_days_);
    rosgraph_msgs::Clock c;
    c.clock = pcc_ros::stamp();
    pub_clock_.publish(c);
  }
  /// Whether lab_status.message still tells of a call that failed.
  bool stale_failure() {
    std::lock_guard<std::mutex> l(mx_);
    return message_.find(" failed: ") != std::string::npos;
  }
  template <class R>
  bool reject(R& rs, const std::string& why) {
    rs.success = false;
    rs.message = why;
    ROS_WARN_STREAM("pcc_sim_node: " << why);
    return true;  // the call itself succeeded: the answer says no
  }
  std::string new_sample(const std::string& msg) {
    // reference positions by stable id (the engine may re-sort the particles during a test)
    const auto& P = lab_.sim().particles;
    ref_.clear();
    ref_.reserve(P.size());
    for (std::size_t k = 0; k < P.size(); ++k) ref_[P.id[k]] = {P.x[k], P.y[k]};
    published_cracks_ = lab_.sim().cracks.size();
    crack_seq_ = 0;  // crack events of a new sample count from 0 (corrosion cracks first)
    counts_sent_ = false;
    set_summary("");
    set_test_type_shown(lab_.test_type());
    publish_markers(true);
    return status(msg);
  }
  void set_test_type_shown(const std::string& t) {
    std::lock_guard<std::mutex> l(mx_);
    test_type_ = t;
  }
  void set_summary(const std::string& s) {
    std::lock_guard<std::mutex> l(mx_);
    summary_ = s;
  }

  // ------------------------------------------------------------ topics
  /// Set the status message (and progress); published now when `now` or the phase changed, else at most
  /// every ~status_period (the test updates it every 100 cycles: publishing each would flood the topic).
  std::string status(const std::string& msg, double progress = -1, bool now = true) {
    pcc_lab::LabStatus st;
    st.header.stamp = pcc_ros::stamp();
    st.header.frame_id = frame_;
    {
      std::lock_guard<std::mutex> l(mx_);
      if (!msg.empty()) message_ = msg;
      if (progress >= 0) progress_ = progress;
      st.phase = pcc_ros::status_phase(lab_.phase(), post_peak_);
      clock_.update(pcc::phase_name(lab_.phase()), progress_);  // the Lab's phase: post_peak is still loading
      const auto t = Clock::now();
      if (!now && st.phase == published_phase_ && std::chrono::duration<double>(t - published_at_).count() < status_period_)
        return msg;
      published_phase_ = st.phase;
      published_at_ = t;
      st.message = message_;
      st.progress = progress_;
      st.elapsed = clock_.phase_elapsed();
      st.eta = clock_.eta();
      st.step = last_.step;
      st.test_id = test_id_;
      st.test_type = test_type_;
      st.axial_strain = last_.axial_strain;
      st.simulated_days = simulated_days_;
      st.axial_stress = last_.axial_stress;
      st.lateral_stress = last_.lateral_stress;
    }
    {
      std::lock_guard<std::mutex> l(mx_);
      last_status_ = st;  // what the actions' feedback reports
    }
    pub_status_.publish(st);
    return msg;
  }
  void publish_sample(const pcc::StressStrainSample& s) {
    tick_sim_clock();
    pub_ss_.publish(pcc_ros::to_msg(s, ss_seq_++, frame_));
    std::lock_guard<std::mutex> l(mx_);
    last_ = s;
  }
  void publish_new_cracks() {
    if (!lab_.has_sample()) return;
    const auto& sim = lab_.sim();
    if (published_cracks_ < sim.cracks.size()) {  // one array per worker step (docs/ros.md, CrackEventArray.msg)
      pcc_lab::CrackEventArray a;
      a.header.stamp = pcc_ros::stamp();
      a.header.frame_id = frame_;
      a.events.reserve(sim.cracks.size() - published_cracks_);
      for (; published_cracks_ < sim.cracks.size(); ++published_cracks_)
        a.events.push_back(pcc_ros::to_msg(sim.cracks[published_cracks_], crack_seq_++, frame_));
      pub_crack_.publish(a);
    }
    if (sim.cracks.size() == counted_cracks_ && counts_sent_) return;  // only when something changed
    counted_cracks_ = sim.cracks.size();
    counts_sent_ = true;
    pub_counts_.publish(pcc_ros::crack_counts(sim, load_crack_start(), frame_));
  }
  /// The first crack of the axial loading, as the summary counts them (issue 30: the counts included the
  /// confinement's cracks); during the confinement none yet; outside a strength test the test's first.
  std::size_t load_crack_start() const {
    if (!lab_.test_running() && lab_.phase() != LabPhase::done) return first_test_crack_;
    try {
      const auto& t = lab_.test();
      if (t.phase() == pcc::BiaxialTest::Phase::confining) return lab_.sim().cracks.size();
      return std::max(first_test_crack_, t.first_loading_crack());
    } catch (const pcc::InputError&) {
      return first_test_crack_;  // a creep test: no strength test object
    }
  }
  void publish_info() {
    auto j = lab_.test_info();
    j["test_id"] = test_id_.load();
    std_msgs::String m;
    m.data = j.dump();
    pub_info_.publish(m);
    pub_typed_info_.publish(pcc_ros::info_msg(j, frame_));  // typed beside the JSON (issue 31)
  }
  void publish_markers(bool force) {
    if (!lab_.has_sample() || pub_markers_.getNumSubscribers() == 0) return;
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - last_markers_).count() < marker_period_) return;
    last_markers_ = now;
    std::string field;
    {
      std::lock_guard<std::mutex> l(mx_);  // dynamic_reconfigure may change it
      field = color_field_;
    }
    pub_markers_.publish(pcc_ros::lab_markers(lab_.sim(), lab_.record().flaws, ref_, field, frame_, pcc_ros::stamp()));
  }

  // ------------------------------------------------------------ worker: tasks first, else 100 test cycles
  void work() {
    auto last_status = Clock::now();
    while (running_ && ros::ok()) {
      auto task = tasks_.next(!(lab_.test_running() && !lab_.holding()), std::chrono::milliseconds(50));
      if (task) {
        task();
        continue;
      }
      if (lab_.test_running() && !(lab_.holding() && lab_.phase() == LabPhase::confined)) step_test();
      if (markers_wanted_.exchange(false)) publish_markers(true);
      if (std::chrono::duration<double>(Clock::now() - last_status).count() > status_period_) {
        last_status = Clock::now();
        tick_sim_clock();
        status("");
        diag_.update();  // publishes at its own ~diagnostic_period (1 s)
      }
    }
  }
  void step_test() {
    bool more = true;
    try {
      more = lab_.advance(100);  // a slice of 100 cycles (fewer when the test ends or reaches a hold)
    } catch (const std::exception& e) {
      status(std::string("simulation error: ") + e.what());
      return;
    }
    publish_new_cracks();
    const auto cur = lab_.test().current();
    {
      std::lock_guard<std::mutex> l(mx_);
      const double strain = last_.axial_strain;
      last_ = cur;
      if (lab_.phase() != LabPhase::loading) last_.axial_strain = strain;  // strains count from the loading
    }
    if (lab_.phase() == LabPhase::loading) {
      post_peak_ = lab_.past_peak();  // the lab's one post-peak rule (Lab::kPostPeakDrop)
      status("axial " + std::to_string(cur.axial_stress / 1e6) + " MPa",
             lab_.loading_fraction(), false);
    } else if (lab_.phase() == LabPhase::confined) {
      status("confined: call start_loading", -1, false);
    }
    publish_markers(false);
    if (more) return;
    auto j = lab_.summary();
    j["test_id"] = test_id_.load();
    set_summary(j.dump());
    std_msgs::String m;
    m.data = j.dump();
    pub_summary_.publish(m);
    pub_typed_summary_.publish(pcc_ros::summary_msg(j, frame_));
    post_peak_ = false;
    publish_markers(true);
    status("test done: " + j.value("stop_reason", std::string()), 1.0);
  }

  ros::NodeHandle nh_, pnh_;
  pcc::Config base_;
  pcc::Lab lab_;
  ros::Publisher pub_ss_, pub_crack_, pub_counts_, pub_status_, pub_info_, pub_summary_, pub_typed_summary_, pub_markers_, pub_creep_;
  ros::Publisher pub_tf_, pub_clock_, pub_typed_info_;
  pcc_lab::LabStatus last_status_;
  boost::recursive_mutex reconfigure_mx_;
  std::unique_ptr<dynamic_reconfigure::Server<pcc_lab::VisualisationConfig>> reconfigure_;
  diagnostic_updater::Updater diag_;
  Clock::time_point diag_t_ = Clock::now();
  std::int64_t diag_step_ = 0;
  using RunTestServer = pcc_ros::RunTestAction<pcc_lab::RunTestAction, pcc_lab::SetConfinement, pcc_lab::StartLoading,
                                               std_srvs::Trigger, pcc_lab::GetSummary>;
  std::unique_ptr<pcc_ros::ServiceAction<pcc_lab::GenerateSampleAction, pcc_lab::GenerateSample>> gen_action_;
  std::unique_ptr<pcc_ros::ServiceAction<pcc_lab::CorrodeAction, pcc_lab::Corrode>> corrode_action_;
  std::unique_ptr<pcc_ros::ServiceAction<pcc_lab::CreepTestAction, pcc_lab::CreepTest>> creep_action_;
  std::unique_ptr<RunTestServer> test_action_;
  std::string parent_frame_ = "map";
  std::vector<ros::ServiceServer> srv_;
  pcc_ros::PositionsById ref_;  // positions at the last new sample, by particle id (displacement colours)
  std::string frame_, color_field_, message_, summary_, files_dir_, published_phase_, test_type_;
  std::vector<std::string> read_dirs_;
  double marker_period_ = 0.5, status_period_ = 0.2, progress_ = 0;
  pcc::ProgressClock clock_;  // elapsed and ETA of the lab's phase (lab_status)
  std::mutex mx_;
  pcc_ros::TaskQueue tasks_;
  pcc::StressStrainSample last_;
  std::atomic<std::uint64_t> test_id_{0};
  std::uint64_t ss_seq_ = 0, crack_seq_ = 0, creep_seq_ = 0;
  double simulated_days_ = 0;  // the last held-load row's simulated time (lab_status.simulated_days)
  std::size_t published_cracks_ = 0, first_test_crack_ = 0, counted_cracks_ = 0;
  bool counts_sent_ = false;
  std::atomic<bool> post_peak_{false};
  Clock::time_point last_markers_, published_at_;
  std::atomic<bool> running_{true}, markers_wanted_{false};
  std::thread worker_;
};

}  // namespace

int main(int argc, char** argv) {
  pcc::set_command_line(argc, argv);  // provenance of the samples save_sample writes
  ros::init(argc, argv, "pcc_sim_node");
  try {
    ros::AsyncSpinner spinner(4);  // long calls wait on the worker; status, summary, stop and reset stay free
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
