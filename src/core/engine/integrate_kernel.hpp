// pcc_lab core: 5. the integrator, compiled into each backend's translation unit (the loop vectorises with
// that unit's instruction set; the arithmetic is the same IEEE arithmetic in each). Private to the engine.
#pragma once
#include "engine_lists.hpp"
#include "pcc_lab/engine/contact_law.hpp"

namespace pcc {
namespace detail {
inline namespace PCC_ISA_NAMESPACE {

/// Leapfrog (central difference) with Cundall local damping (contact_law.hpp local_damping) of particles
/// [p0, p1): v(t+dt/2) = v(t-dt/2) + F_d(t)/m*dt, x(t+dt) = x(t) + v(t+dt/2)*dt, and the same for the
/// rotation with I. Reads and zeroes the resultant records Fr (in particle order); keeps the maxima of the
/// rebuild and blow-up checks in red. Units: m, m/s, rad/s, N, N m, kg, kg m^2, s.
inline void integrate_kernel(const IntegrateArgs& a, std::int64_t p0, std::int64_t p1, double* Fr, Reduce& red) {
  const double h = a.dt, alpha = a.damping;
  double* __restrict x = a.x;
  double* __restrict y = a.y;
  double* __restrict vx = a.vx;
  double* __restrict vy = a.vy;
  double* __restrict w = a.w;
  double* __restrict th = a.theta;
  const double* __restrict r = a.r;
  const double* __restrict im = a.inv_m;
  const double* __restrict iI = a.inv_I;
  double* __restrict fx = a.fx;
  double* __restrict fy = a.fy;
  double* __restrict mz = a.mz;
  Acc* __restrict F = reinterpret_cast<Acc*>(Fr);  // F[p - p0]: particle p's record
  const double* __restrict x0 = a.x0;
  const double* __restrict y0 = a.y0;
  const double* __restrict r0 = a.r0;
  double md2 = red.md2, mdr = red.mdr, mv2 = red.mv2, mw = red.mw;
  double probe = red.probe;  // sum of v - v: 0 while every new velocity is finite, NaN otherwise
#pragma omp simd reduction(max : md2, mdr, mv2, mw) reduction(+ : probe)
  for (std::int64_t p = p0; p < p1; ++p) {
    const double Fx = F[p - p0].fx, Fy = F[p - p0].fy, Mz = F[p - p0].mz;
    F[p - p0].fx = 0; F[p - p0].fy = 0; F[p - p0].mz = 0; F[p - p0].pad = 0;  // zero for the next cycle
    fx[p] = Fx; fy[p] = Fy; mz[p] = Mz;
    const double nvx = vx[p] + local_damping(Fx, vx[p], alpha) * im[p] * h;
    const double nvy = vy[p] + local_damping(Fy, vy[p], alpha) * im[p] * h;
    const double nw = w[p] + local_damping(Mz, w[p], alpha) * iI[p] * h;
    vx[p] = nvx; vy[p] = nvy; w[p] = nw;
    x[p] += nvx * h; y[p] += nvy * h; th[p] += nw * h;
    const double dx = x[p] - x0[p], dy = y[p] - y0[p];
    md2 = vmax(dx * dx + dy * dy, md2);
    mdr = vmax(r[p] - r0[p], mdr);
    mv2 = vmax(nvx * nvx + nvy * nvy, mv2);
    mw = vmax(vabs(nw), mw);
    probe += (nvx - nvx) + (nvy - nvy) + (nw - nw);
  }
  red.md2 = md2; red.mdr = mdr; red.mv2 = mv2; red.mw = mw; red.probe = probe;
}

}  // namespace PCC_ISA_NAMESPACE
}  // namespace detail
}  // namespace pcc
