// pcc_sim_node: the long phases as actionlib actions (issue 31), beside the services that stay the short
// form for scripts: generate_sample_action, corrode_action, creep_test_action (each the service of that
// name, run with feedback and a working cancel) and run_test_action (set_confinement, start_loading, to the
// test's end). One implementation of each phase: an action calls the node's own service, so the checks,
// the worker and the records are the service's; the action adds the feedback (lab_status: phase,
// progress, elapsed, ETA) and turns a cancel into the lab's cancel (genesis: the previous sample kept;
// corrosion: rolled back; creep: ended where it is) or stop (a loading test: operator_stop, its summary the result).
#pragma once
#include <actionlib/server/simple_action_server.h>
#include <ros/ros.h>

#include <chrono>
#include <functional>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include "pcc_lab/LabStatus.h"

namespace pcc_ros {

/// What an action needs of the node: the last lab_status, and the cancel of the running phase.
struct ActionHooks {
  std::function<pcc_lab::LabStatus()> status;  ///< the last published lab_status (a copy)
  std::function<void()> cancel;                ///< genesis / corrosion / creep: the lab's cancel
};

/// The types of an actionlib action, named once for both servers below.
template <class Action>
struct ActionTypes {
  using Server = actionlib::SimpleActionServer<Action>;
  using Goal = typename Action::_action_goal_type::_goal_type;
  using Result = typename Action::_action_result_type::_result_type;
  using Feedback = typename Action::_action_feedback_type::_feedback_type;
};

template <class F>
void fill_common(F& fb, const pcc_lab::LabStatus& s) {
  fb.phase = s.phase;
  fb.progress = s.progress;
  fb.elapsed = s.elapsed;
  fb.eta = s.eta;
  fb.message = s.message;
}

/// An action that runs the node's service `service` (type Srv): goal -> request by `to_request`, response ->
/// result by `to_result`, feedback every 0.2 s from lab_status (plus `extra(feedback, status)`).
template <class Action, class Srv>
class ServiceAction {
 public:
  using Server = typename ActionTypes<Action>::Server;
  using Goal = typename ActionTypes<Action>::Goal;
  using Result = typename ActionTypes<Action>::Result;
  using Feedback = typename ActionTypes<Action>::Feedback;

  ServiceAction(ros::NodeHandle& nh, const std::string& name, const std::string& service, ActionHooks hooks,
                std::function<void(const Goal&, typename Srv::Request&)> to_request,
                std::function<void(const typename Srv::Response&, Result&)> to_result,
                std::function<void(Feedback&, const pcc_lab::LabStatus&)> extra = {})
      : nh_(nh), service_(nh.resolveName(service)), hooks_(std::move(hooks)), to_request_(std::move(to_request)),
        to_result_(std::move(to_result)), extra_(std::move(extra)),
        server_(nh, name, [this](const typename Server::GoalConstPtr& g) { execute(*g); }, false) {
    server_.start();
  }

 private:
  void execute(const Goal& goal) {
    Srv srv;
    to_request_(goal, srv.request);
    auto call = std::async(std::launch::async, [this, &srv] { return ros::service::call(service_, srv); });
    bool cancelled = false;
    // feedback on every new lab_status (polled every 50 ms: a short genesis still reports), at least every 0.2 s
    auto last_sent = std::chrono::steady_clock::now();
    ros::Time last_stamp;
    while (call.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      if (server_.isPreemptRequested() && !cancelled) {
        hooks_.cancel();
        cancelled = true;
      }
      const pcc_lab::LabStatus s = hooks_.status();
      const auto now = std::chrono::steady_clock::now();
      if (s.header.stamp == last_stamp && now - last_sent < std::chrono::milliseconds(200)) continue;
      last_stamp = s.header.stamp;
      last_sent = now;
      Feedback fb;
      fill_common(fb, s);
      if (extra_) extra_(fb, s);
      server_.publishFeedback(fb);
    }
    const bool called = call.get();
    Result r;
    to_result_(srv.response, r);
    if (!called) {
      r.success = false;
      r.message = "the service " + service_ + " could not be called";
      server_.setAborted(r, r.message);
    } else if (cancelled || server_.isPreemptRequested()) {
      server_.setPreempted(r, r.message);
    } else if (r.success) {
      server_.setSucceeded(r, r.message);
    } else {
      server_.setAborted(r, r.message);
    }
  }

  ros::NodeHandle nh_;
  std::string service_;
  ActionHooks hooks_;
  std::function<void(const Goal&, typename Srv::Request&)> to_request_;
  std::function<void(const typename Srv::Response&, Result&)> to_result_;
  std::function<void(Feedback&, const pcc_lab::LabStatus&)> extra_;
  Server server_;
};

/// run_test_action: set_confinement and start_loading (the node's services), then the test to its end,
/// with feedback; a cancel is stop_loading (operator_stop); the result is the test's summary.
template <class Action, class Confine, class Start, class Stop, class Summary>
class RunTestAction {
 public:
  using Server = typename ActionTypes<Action>::Server;
  using Goal = typename ActionTypes<Action>::Goal;
  using Result = typename ActionTypes<Action>::Result;
  using Feedback = typename ActionTypes<Action>::Feedback;

  RunTestAction(ros::NodeHandle& nh, const std::string& name, ActionHooks hooks, std::function<std::uint32_t()> test_id,
                std::function<void(const std::string& json, Result&)> from_summary)
      : nh_(nh), hooks_(std::move(hooks)), test_id_(std::move(test_id)), from_summary_(std::move(from_summary)),
        server_(nh, name, [this](const typename Server::GoalConstPtr& g) { execute(*g); }, false) {
    server_.start();
  }

 private:
  template <class S>
  bool call_or_abort(const char* name, S& srv, Result& r) {
    if (ros::service::call(nh_.resolveName(name), srv) && srv.response.success) return true;
    r.success = false;
    r.message = std::string(name) + " failed: " + srv.response.message;
    server_.setAborted(r, r.message);
    return false;
  }
  void execute(const Goal& goal) {
    Result r;
    Confine confine;
    confine.request.pressure = goal.confining_stress;
    if (!call_or_abort("set_confinement", confine, r)) return;
    const std::uint32_t id = test_id_();
    r.test_id = id;
    Start start;
    start.request.strain_rate = goal.strain_rate;
    start.request.stop_peak_fraction = goal.stop_peak_fraction;
    start.request.max_axial_strain = goal.max_axial_strain;
    if (!call_or_abort("start_loading", start, r)) {
      Stop stop;  // the confinement of a test that cannot load is ended
      ros::service::call(nh_.resolveName("stop_loading"), stop);
      return;
    }
    bool stopped = false;
    pcc_lab::LabStatus s;
    while (ros::ok()) {
      s = hooks_.status();
      // the test is over when its status leaves the test phases, or a newer test (or sample) follows at once
      // (a client that starts the next sample within one poll: the `done` status may never be seen here)
      const bool running = s.phase == pcc_lab::LabStatus::CONFINING || s.phase == pcc_lab::LabStatus::CONFINED ||
                           s.phase == pcc_lab::LabStatus::LOADING || s.phase == pcc_lab::LabStatus::POST_PEAK;
      if (s.test_id > id || (s.test_id == id && !running)) break;
      if (server_.isPreemptRequested() && !stopped) {
        Stop stop;
        ros::service::call(nh_.resolveName("stop_loading"), stop);
        stopped = true;
      }
      Feedback fb;
      fill_common(fb, s);
      fb.axial_strain = s.axial_strain;
      fb.axial_stress = s.axial_stress;
      server_.publishFeedback(fb);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    Summary sum;
    ros::service::call(nh_.resolveName("get_summary"), sum);
    r.success = s.phase != pcc_lab::LabStatus::ERROR && sum.response.success;
    r.message = s.message;
    r.json = sum.response.json;
    if (!r.json.empty()) from_summary_(r.json, r);
    if (stopped) server_.setPreempted(r, r.message);
    else if (r.success) server_.setSucceeded(r, r.message);
    else server_.setAborted(r, r.message);
  }

  ros::NodeHandle nh_;
  ActionHooks hooks_;
  std::function<std::uint32_t()> test_id_;
  std::function<void(const std::string&, Result&)> from_summary_;
  Server server_;
};

}  // namespace pcc_ros
