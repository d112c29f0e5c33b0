// pcc_sim_node: the lab's state as ROS messages (stress-strain rows, crack events and counts, the rviz
// picture) and the node's config from its parameters. Message assembly only; the state comes from the core.
#pragma once
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include "pcc_lab/Corrode.h"
#include "pcc_lab/CrackCounts.h"
#include "pcc_lab/CreepSample.h"
#include "pcc_lab/GenerateSample.h"
#include "pcc_lab/CrackEvent.h"
#include "pcc_lab/CrackEventArray.h"
#include "pcc_lab/TestSummary.h"
#include "pcc_lab/TestInfo.h"
#include "pcc_lab/LabStatus.h"
#include "pcc_lab/Porosity.h"
#include "pcc_lab/StressStrain.h"
#include "pcc_lab/CreepSample.h"
#include "pcc_lab/lab/biaxial.hpp"
#include "pcc_lab/base/config.hpp"
#include "pcc_lab/jobs/lab.hpp"
#include "pcc_lab/pcc/probe.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <cstdint>
#include <array>
#include <unordered_map>
#include <vector>

#include "pcc_lab/lab/flaws.hpp"
#include "pcc_lab/engine/simulation.hpp"

namespace pcc_ros {

/// Work for the node's one worker thread: run() (any thread) queues a task and waits for its answer, an
/// exception becoming the message; the worker takes tasks with next() between test cycles.
class TaskQueue {
 public:
  bool run(const std::function<std::string()>& f, std::string& message) {
    auto task = std::make_shared<std::packaged_task<std::string()>>(f);
    auto fut = task->get_future();
    {
      std::lock_guard<std::mutex> l(mx_);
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
  /// The next task; when none is queued and `idle`, waits up to `wait` for one. Empty if none.
  std::function<void()> next(bool idle, std::chrono::milliseconds wait) {
    std::unique_lock<std::mutex> l(mx_);
    if (tasks_.empty() && idle) cv_.wait_for(l, wait);
    if (tasks_.empty()) return {};
    auto t = std::move(tasks_.front());
    tasks_.pop_front();
    return t;
  }
  void wake() { cv_.notify_all(); }
  /// Tasks waiting for the worker (/diagnostics: queue depth).
  std::size_t depth() {
    std::lock_guard<std::mutex> l(mx_);
    return tasks_.size();
  }

 private:
  std::mutex mx_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> tasks_;
};

/// The node's config: ~config (a YAML file; '' the default config), ~overrides ("key=value" list or one
/// string), ~seed and ~threads (< 0 keep), validated.
pcc::Config node_config(ros::NodeHandle& pnh);
/// The folders of the node's files: `files_dir` (~files_dir, default ~/pcc_lab_results), where save_sample
/// writes, and the folders reads may come from: files_dir, ~read_dirs (':'-separated), the config's folder.
std::vector<std::string> lab_folders(ros::NodeHandle& pnh, std::string& files_dir);
pcc_lab::StressStrain to_msg(const pcc::StressStrainSample& s, std::uint64_t seq, const std::string& frame);
/// A row of a held-load record (lab/creep.hpp), every descriptor field by name.
pcc_lab::CreepSample to_msg(const pcc::CreepSample& s, std::uint64_t seq, const std::string& frame);
/// The typed summary (SI units) of a summary JSON (pcc::Lab::summary() plus test_id).
pcc_lab::TestSummary summary_msg(const nlohmann::ordered_json& j, const std::string& frame);
/// The typed test_info (pcc_lab/TestInfo) of Lab::test_info()'s JSON plus its test_id.
pcc_lab::TestInfo info_msg(const nlohmann::ordered_json& j, const std::string& frame);
pcc_lab::CrackEvent to_msg(const pcc::CrackEvent& e, std::uint64_t seq, const std::string& frame);
/// A virtual NMR probe reading of the DEM sample (source "dem") with the sample's treatment.
pcc_lab::Porosity to_msg(const pcc::PorosityMeasurement& m, const pcc::LabRecord& r, const std::string& frame);
/// LabStatus.phase of a Lab phase (loading past 95 % of the peak on the way down: post_peak).
std::string status_phase(pcc::LabPhase p, bool post_peak);
/// The config of a generate_sample request: the node's config, `material_file` merged on top (read only from
/// `read_dirs`), width, height, rmin (0 keeps) and seed (< 0 keeps); InputError naming a bad field.
pcc::Config sample_config(const pcc::Config& base, const pcc_lab::GenerateSample::Request& rq,
                          const std::vector<std::string>& read_dirs);
/// The corrosion settings of a corrode request on top of the lab's (increments <= 0 keep).
pcc::CorrosionConfig corrosion_config(const pcc::CorrosionConfig& base, const pcc_lab::Corrode::Request& rq);
/// Cumulative counts: corrosion cracks, and the test's tensile / shear cracks (events from `first_test_crack`).
pcc_lab::CrackCounts crack_counts(const pcc::Simulation& sim, std::size_t first_test_crack, const std::string& frame);

/// The stamp of every message the node publishes: wall time, or with ~use_sim_clock the simulated time
/// (the DEM time [s], plus the simulated days x 86400 s of held loads and corrosion), which the node then
/// also publishes on /clock (docs/ros.md "Frames and time").
ros::Time stamp();
void use_sim_clock(bool on);
bool sim_clock();
/// The simulated time now [s] (>= 0): sets what stamp() returns under the sim clock.
void set_sim_time(double seconds);

/// `field`: displacement (from `ref`, the reference positions by particle id: particles.id), stress (mean |Fn|/A of a particle's bonds) or damage (broken
/// fraction of its bonds). Namespaces particles (4 radius bins), bonds, cracks, walls, flaws.
using PositionsById = std::unordered_map<std::int64_t, std::array<double, 2>>;
visualization_msgs::MarkerArray lab_markers(const pcc::Simulation& sim, const std::vector<pcc::Flaw>& flaws,
                                            const PositionsById& ref,
                                            const std::string& field, const std::string& frame, const ros::Time& stamp);

}  // namespace pcc_ros
