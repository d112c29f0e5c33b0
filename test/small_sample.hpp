// A small sample (~750 disks, 20 x 40 mm) for regression and protocol tests: seconds, not minutes.
// Loaded at 5 /s (the default 1.25 /s is set for the 100 mm sample; waves cross this one 2.5x faster, and
// halving 5 /s changes its peak by ~1 %: ctest -L slow). The CLI, ROS and figure tests use the same
// overrides (test/test_cli.sh SMALL, test/ros/rostest_helpers.py SMALL_OVERRIDES).
#pragma once
#include "pcc_lab/base/config.hpp"
#include "pcc_lab/jobs/app.hpp"

namespace pcc_test {
inline pcc::Config small_config(std::int64_t seed = 1) {
  pcc::Config c;
  c.seed = seed;
  c.sample.width = 0.02;
  c.sample.height = 0.04;
  c.sample.rmin = 0.4e-3;
  c.output.progress = false;
  c.simulation.threads = 1;
  c.test.axial_strain_rate = 5.0;
  return c;
}
/// The CLI's biaxial job on a config (any test type), its JSON without the wall time.
inline nlohmann::ordered_json run_job(const pcc::Config& c) {
  pcc::BiaxialJob job;
  job.config = c;
  auto j = pcc::run_biaxial_job(job);
  j.erase("wall_seconds");
  return j;
}
}  // namespace pcc_test
