// A small sample (~750 disks, 20 x 40 mm) for regression and protocol tests: seconds, not minutes.
#pragma once
#include "pcc_lab/config.hpp"

namespace pcc_test {
inline pcc::Config small_config(std::int64_t seed = 1) {
  pcc::Config c;
  c.seed = seed;
  c.sample.width = 0.02;
  c.sample.height = 0.04;
  c.sample.rmin = 0.4e-3;
  c.output.progress = false;
  c.simulation.threads = 1;
  return c;
}
}  // namespace pcc_test
