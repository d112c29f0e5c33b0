// pcc_lab core: the driver of the fixes (fix.hpp): the one loop around Simulation::step().
#include "pcc_lab/engine/fix.hpp"

#include "pcc_lab/engine/simulation.hpp"

namespace pcc {

namespace {
/// The fixes of one run, installed in the cycle for its duration (also when a cycle throws).
struct Installed {
  Simulation& sim;
  std::vector<Fix*> saved;
  Installed(Simulation& s, const std::vector<Fix*>& f) : sim(s), saved(s.fixes) {
    sim.fixes.insert(sim.fixes.end(), f.begin(), f.end());
  }
  ~Installed() { sim.fixes = saved; }
};
}  // namespace

std::int64_t run_fixes(Simulation& sim, const std::vector<Fix*>& fixes, const RunControl& ctl) {
  if (fixes.empty() || !fixes.front()) return 0;
  Fix& protocol = *fixes.front();
  Installed scope(sim, fixes);
  if (ctl.check_cancel) ctl.check_cancel();
  std::int64_t n = 0;
  while ((ctl.max_cycles < 0 || n < ctl.max_cycles) && protocol.proceed(sim)) {
    sim.step();
    ++n;
    if (ctl.checkpoint && ctl.checkpoint_every > 0 && sim.step_count % ctl.checkpoint_every == 0) ctl.checkpoint(sim);
    if ((ctl.report_every > 0 && n % ctl.report_every == 0) || protocol.milestone()) {
      if (ctl.check_cancel) ctl.check_cancel();
      if (ctl.report) ctl.report(protocol, sim);
    }
  }
  return n;
}

}  // namespace pcc
