// pcc_lab core: processes on the cycle ("fixes") and the one driver that runs them.
//
// A process that acts on the sample while it is cycled (the genesis growth and stress servo, a corrosion
// increment and its relaxation, the confinement and loading of a test) is a Fix: the cycle
// (Simulation::step) calls every installed fix at two documented points, and the driver (run_fixes) asks the
// protocol fix before each cycle whether to go on. So there is one loop around Simulation::step() in the
// code base (run_fixes, fix.cpp), and progress, the ETA, cancel and checkpoints work alike for every phase.
// The shape follows LAMMPS's fixes (fix.h: initial_integrate / end_of_step masks, driven by modify.cpp),
// MercuryDPM's actionsBeforeTimeStep / actionsAfterTimeStep and YADE's O.engines list.
//
// The cycle, with the hooks (simulation.hpp has the stages):
//   fix.pre_cycle        for every installed fix, in order: what this cycle integrates (radii, wall
//                        velocities, bond geometry)
//   1-6 the engine's stages: neighbour upkeep, contacts, bonds, walls, integration, wall motion
//   fix.end_of_cycle     for every installed fix, in order: measure, record, decide
// There is no hook between the forces and the integration: the engine fuses them tile by tile (the force
// of a particle is complete and integrated while its records are in cache; simulation.cpp), so a process
// acts through what it sets before the cycle (an external force, a wall velocity, a bond property).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace pcc {

class Simulation;

class Fix {
 public:
  virtual ~Fix() = default;
  /// The process, as reported ("genesis", "corroding", "confining", "loading", ...).
  virtual std::string name() const = 0;
  /// Called by the driver before each cycle of the protocol fix: false ends the run (the process is
  /// complete, or holds: an operator hold), and no cycle follows. Companion fixes are not asked.
  virtual bool proceed(Simulation&) { return true; }
  /// Hook 1, the first stage of the cycle.
  virtual void pre_cycle(Simulation&) {}
  /// Hook 2, the last stage of the cycle (after the blow-up check).
  virtual void end_of_cycle(Simulation&) {}
  /// Progress through the process, 0..1 (negative: unknown), and a line on what it is doing.
  virtual double fraction() const { return -1; }
  virtual std::string detail() const { return {}; }
  /// True for the one cycle after which the fix wants a report now (an increment done, a phase change).
  virtual bool milestone() const { return false; }
};

/// How the driver runs: reports (progress, ETA: the caller's ProgressClock), cancel, checkpoints, a budget.
struct RunControl {
  std::int64_t report_every = 500;  ///< cycles between reports (and cancel checks)
  /// Progress report: the protocol fix and the simulation, every report_every cycles and at milestones.
  std::function<void(const Fix&, const Simulation&)> report;
  /// Called with every report and before the first cycle; throws to cancel the run (the state stays as the
  /// last full cycle left it).
  std::function<void()> check_cancel;
  /// Called after every cycle whose Simulation::step_count is a multiple of checkpoint_every (> 0): a
  /// resumed run writes its checkpoints where the uninterrupted one does.
  std::function<void(const Simulation&)> checkpoint;
  std::int64_t checkpoint_every = 0;
  std::int64_t max_cycles = -1;  ///< return after this many cycles (a slice: the ROS node's), < 0: no limit
};

/// The one loop around Simulation::step(). Installs `fixes` in the cycle (fixes[0] is the protocol: its
/// proceed() ends the run; the others act alongside it, e.g. a load held during corrosion), cycles until the
/// protocol stops or max_cycles, and uninstalls them, also when a cycle throws. Returns the cycles run.
std::int64_t run_fixes(Simulation& sim, const std::vector<Fix*>& fixes, const RunControl& ctl = {});
inline std::int64_t run_fix(Simulation& sim, Fix& fix, const RunControl& ctl = {}) { return run_fixes(sim, {&fix}, ctl); }

/// A fixed number of cycles, with an optional action before each (e.g. a wall servo): settling and
/// relaxation stages.
class CycleFix : public Fix {
 public:
  CycleFix(std::string name, std::int64_t cycles, std::function<void(Simulation&)> before = {})
      : name_(std::move(name)), cycles_(cycles), before_(std::move(before)) {}
  std::string name() const override { return name_; }
  bool proceed(Simulation&) override { return done_ < cycles_; }
  void pre_cycle(Simulation& s) override {
    if (before_) before_(s);
  }
  void end_of_cycle(Simulation&) override { ++done_; }
  double fraction() const override { return cycles_ > 0 ? double(done_) / cycles_ : 1.0; }
  std::int64_t cycles_done() const { return done_; }

 private:
  std::string name_;
  std::int64_t cycles_, done_ = 0;
  std::function<void(Simulation&)> before_;
};

/// `n` plain cycles (no process): the engine's tests and the benchmark.
inline std::int64_t run_cycles(Simulation& sim, std::int64_t n) {
  CycleFix c("cycles", n);
  return run_fix(sim, c);
}

}  // namespace pcc
