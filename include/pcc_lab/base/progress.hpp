#pragma once
// Elapsed time and ETA of a long run, for the CLI's progress lines and the ROS node's lab_status (one
// place, so both say the same).
#include <chrono>
#include <string>

namespace pcc {

class ProgressClock {
 public:
  ProgressClock() : start_(std::chrono::steady_clock::now()), phase_start_(start_) {}
  /// The run is in `phase`, a fraction `fraction` (0..1) through it; a new phase restarts the phase clock.
  void update(const std::string& phase, double fraction);
  /// Restart everything (a new run).
  void restart();
  /// [s] since the start of the run.
  double elapsed() const;
  /// [s] since the current phase started.
  double phase_elapsed() const;
  /// [s] left in the current phase, from its pace so far: phase_elapsed * (1 - f) / f; negative (unknown)
  /// before 1 % of the phase or its first second.
  double eta() const;

 private:
  std::chrono::steady_clock::time_point start_, phase_start_;
  std::string phase_;
  double fraction_ = 0;
};

}  // namespace pcc
