// pcc_lab core: the scalar engine backend (baseline ISA, one lane at a time) and the backend choice.
#include <string>

#include "engine_lists.hpp"
#include "integrate_kernel.hpp"
#include "links_generic.hpp"
#include "pcc_lab/base/config.hpp"

namespace pcc {
namespace detail {

void add_break(std::vector<BondBreak>& broken, std::int32_t bond, CrackMode mode) { broken.push_back({bond, mode}); }

void links_scalar(const LinkArgs& a, std::size_t c0, std::size_t c1, std::vector<BondBreak>& broken) {
  links_generic<double, 1>(a, c0, c1, broken);
}

void pack_scalar(const double* x, const double* y, const double* vx, const double* vy, const double* w,
                 const double* r, Hot* hot, const std::uint32_t* slot, std::int64_t p0, std::int64_t p1) {
  for (std::int64_t p = p0; p < p1; ++p) {
    Hot& o = hot[slot[p]];
    o.x = x[p]; o.y = y[p]; o.vx = vx[p]; o.vy = vy[p]; o.w = w[p]; o.r = r[p]; o.pad0 = 0; o.pad1 = 0;
  }
}

namespace {
#ifdef PCC_X86_BACKENDS
// what the CPU and the OS run (GCC's cpu model checks the OS-enabled register state, XGETBV)
bool cpu_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}
bool cpu_avx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("bmi2");
}
const Backend kAvx2{"avx2", &links_avx2, &pack_scalar, &integrate_avx2};
const Backend kAvx512{"avx512", &links_avx512, &pack_avx512, &integrate_avx512};
#else  // no x86 backends in this build
bool cpu_avx2() { return false; }
bool cpu_avx512() { return false; }
const Backend kAvx2{"avx2", &links_scalar, &pack_scalar, &integrate_scalar};  // never selected
const Backend kAvx512{"avx512", &links_scalar, &pack_scalar, &integrate_scalar};
#endif
const Backend kScalar{"scalar", &links_scalar, &pack_scalar, &integrate_scalar};
}  // namespace

const Backend& select_backend(const std::string& name) {
  if (name == "auto") return cpu_avx512() ? kAvx512 : cpu_avx2() ? kAvx2 : kScalar;
  if (name == "scalar") return kScalar;
  if (name == "avx2") {
    if (!cpu_avx2()) throw InputError("config key 'simulation.backend': this CPU has no AVX2 (use auto or scalar)");
    return kAvx2;
  }
  if (name == "avx512") {
    if (!cpu_avx512())
      throw InputError("config key 'simulation.backend': this CPU lacks AVX-512 F/VL/BW/DQ (use auto, avx2 or scalar)");
    return kAvx512;
  }
  throw InputError("config key 'simulation.backend' must be auto, scalar, avx2 or avx512 (got '" + name + "')");
}

void integrate_scalar(const IntegrateArgs& a, std::int64_t p0, std::int64_t p1, double* F, Reduce& red) {
  integrate_kernel(a, p0, p1, F, red);
}

}  // namespace detail

std::vector<std::string> available_backends() {
  std::vector<std::string> out{"scalar"};
  if (detail::cpu_avx2()) out.push_back("avx2");
  if (detail::cpu_avx512()) out.push_back("avx512");
  return out;
}

}  // namespace pcc
