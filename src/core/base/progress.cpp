#include "pcc_lab/base/progress.hpp"

namespace pcc {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

void ProgressClock::update(const std::string& phase, double fraction) {
  if (phase != phase_) {
    phase_ = phase;
    phase_start_ = std::chrono::steady_clock::now();
  }
  fraction_ = fraction;
}

void ProgressClock::restart() {
  start_ = phase_start_ = std::chrono::steady_clock::now();
  phase_.clear();
  fraction_ = 0;
}

double ProgressClock::elapsed() const { return seconds_since(start_); }
double ProgressClock::phase_elapsed() const { return seconds_since(phase_start_); }

double ProgressClock::eta() const {
  const double t = phase_elapsed();
  if (!(fraction_ > 0.01) || fraction_ >= 1.0 || t < 1.0) return -1;
  return t * (1.0 - fraction_) / fraction_;
}

}  // namespace pcc
