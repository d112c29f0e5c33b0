// pcc_lab core: the loop structures of the force stage and the engine backends. Private to the engine
// (src/core); the public face is Simulation (simulation.hpp).
//
// The force stage walks "links" in chunks of 8. A link is a listed pair (linear contact) with, where the
// pair is bonded, its parallel bond, or a bond whose pair is not listed; both laws share the pair's
// kinematics and their forces are added to the two particles once per link. Per particle block the
// chunks are cut into tiles of particles (Tile); the packed state and resultants of the tiles in flight
// sit in a ring of records that stays in cache (slot_). Every backend reads the same chunks and adds the
// same lanes in the same order: the backends differ in how many lanes they compute at once, never in
// the arithmetic (the laws are the templates of contact_law.hpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pcc_lab/engine/contact_law.hpp"  // PCC_ISA_NAMESPACE
#include "pcc_lab/engine/model.hpp"

namespace pcc {
namespace detail {

/// Packed particle state of the hot loops: one cache line per particle {x, y, vx, vy, w, r, 0, 0}.
struct alignas(64) Hot {
  double x, y, vx, vy, w, r, pad0, pad1;
};
/// Packed resultant {fx, fy, mz, scratch}; zero at the start of every cycle.
struct alignas(32) Acc {
  double fx, fy, mz, pad;
};

/// 8 links. Lanes: pmask (pairs), bmask (bonds); compact: the lanes' pair (bond) indices are kp0, kp0+1,
/// ... (kb0, ...) in lane order, else LinkCold::kp (kb). Padding lanes (>= n) copy lane 0, masked off.
struct alignas(64) LinkChunk {
  std::uint32_t a8[8], b8[8];  // record slots (slot_) of the two ends times 8
  std::int32_t kp0, kb0;
  std::uint32_t n, pmask, bmask, pcompact, bcompact, pad_;
  // no bond lane can break while |M| <= mom_lim, Fn >= fn_lim and |Fs| <= fs_lim (conservative limits
  // from the lanes' 1/A, Rbar/I and strengths); a backend may skip the exact check of Eq. 6 then
  double mom_lim, fn_lim, fs_lim, pad2_;
  double kn[8], ks[8], knA[8], ksA[8], knI[8];  // contact kn, ks [N/m]; bond kbar_n*A, kbar_s*A [N/m], kbar_n*I [N m]
};
/// The lanes' pair and bond indices (every lane; 0 where it has none): read for scattered state and, when a
/// bond may break, to fetch its 1/A, Rbar/I and strengths from the bond arrays (LinkArgs), the one copy.
struct alignas(64) LinkCold {
  std::int32_t kp[8], kb[8];
};

inline namespace PCC_ISA_NAMESPACE {  // inline code compiled per instruction set: one copy each
/// Pair / bond index of lane l of a chunk.
inline std::int32_t lane_pair(const LinkChunk& C, const LinkCold& K, int l) {
  return C.pcompact ? C.kp0 + __builtin_popcount(C.pmask & ((1u << l) - 1)) : K.kp[l];
}
inline std::int32_t lane_bond(const LinkChunk& C, const LinkCold& K, int l) {
  return C.bcompact ? C.kb0 + __builtin_popcount(C.bmask & ((1u << l) - 1)) : K.kb[l];
}
}  // namespace PCC_ISA_NAMESPACE

/// Tiles of a block: particles [p0, p1), the chunks [c0, c1) of the links whose first particle lies
/// there, the wall candidates [w0, w1) of each wall among them; links reach up to particle pack_hi.
struct Tile {
  std::int64_t p0, p1, pack_hi;
  std::int32_t c0, c1;
  std::int32_t w0[4], w1[4];
};

/// A bond that reached its strength in a link kernel; the caller records it (crack event, zero forces).
struct BondBreak {
  std::int32_t bond;
  CrackMode mode;
};

/// The loop structures, rebuilt with the lists (Simulation::derive_lists).
struct EngineLists {
  std::vector<Hot> hot;
  std::vector<Acc> acc;
  std::vector<std::uint32_t> slot;  // record of particle p: hot[slot[p]], acc[slot[p]]
  std::int64_t ring = 8;            // records per block ring (a power of two)
  std::vector<std::vector<LinkChunk>> chunks;  // per block, then the boundary
  std::vector<std::vector<LinkCold>> cold;
  std::vector<std::vector<Tile>> tiles;        // per block
  std::vector<std::int64_t> early;             // per block: [early[2b], early[2b+1]) integrated in the block pass
  std::vector<std::vector<BondBreak>> broken;  // per block and boundary: scratch of the link kernels
};

// ---------------------------------------------------------------- backends
/// What a link kernel reads and writes.
struct LinkArgs {
  const LinkChunk* chunks;
  const LinkCold* cold;
  const double* P;  // Hot records
  double* F;        // Acc records
  double* pair_fs;
  double* pair_fn;
  const std::uint8_t* intact;
  double* bond_fn;
  double* bond_fs;
  double* bond_mom;
  // the exact breakage check (Eq. 5-6) of a lane that may break: 1/A = 1/area, Rbar/I = rbar/inertia, the
  // strengths sigma_c, tau_c [m^2, m, m^4, Pa] (Bonds; rebuilt lists whenever they change: bonds_changed)
  const double* bond_area;
  const double* bond_rbar;
  const double* bond_inertia;
  const double* bond_sc;
  const double* bond_tc;
  std::int64_t bonds;
  double dt, mu;
};
/// Append a break (compiled once, in the baseline unit: the instruction-set units use no std:: code).
void add_break(std::vector<BondBreak>& broken, std::int32_t bond, CrackMode mode);

/// What the integrator reads and writes: particle arrays, 1/m, 1/I, the Verlet reference state.
struct IntegrateArgs {
  double *x, *y, *vx, *vy, *w, *theta;
  const double *r, *inv_m, *inv_I;
  double *fx, *fy, *mz;  // the resultants stay visible in the public arrays
  const double *x0, *y0, *r0;
  double dt, damping;
};
/// Maxima of the rebuild and blow-up checks: displacement^2 since the rebuild, radius growth, speed^2,
/// spin; probe: sum of v - v (0 while every velocity is finite).
struct Reduce {
  double md2 = 0, mdr = 0, mv2 = 0, mw = 0, probe = 0;
};
/// 5. Leapfrog with Cundall local damping of particles [p0, p1); F: their resultant records (Acc, in
/// order), read and zeroed.
using IntegrateFn = void (*)(const IntegrateArgs&, std::int64_t p0, std::int64_t p1, double* F, Reduce& red);

/// Contacts and bonds of chunks [c0, c1): the laws of contact_law.hpp, resultants added lane by lane in
/// link order. Broken bonds are appended to `broken` (their forces left as they were).
using LinksFn = void (*)(const LinkArgs&, std::size_t c0, std::size_t c1, std::vector<BondBreak>& broken);
/// Packed records of particles [p0, p1) from the particle arrays.
using PackFn = void (*)(const double* x, const double* y, const double* vx, const double* vy, const double* w,
                        const double* r, Hot* hot, const std::uint32_t* slot, std::int64_t p0, std::int64_t p1);

struct Backend {
  const char* name;
  LinksFn links;
  PackFn pack;
  IntegrateFn integrate;
};

// scalar.cpp (baseline ISA), backend_avx2.cpp (-mavx2), backend_avx512.cpp (-mavx512f/vl/bw/dq -mbmi2)
void links_scalar(const LinkArgs&, std::size_t, std::size_t, std::vector<BondBreak>&);
void pack_scalar(const double*, const double*, const double*, const double*, const double*, const double*, Hot*,
                 const std::uint32_t*, std::int64_t, std::int64_t);
void links_avx2(const LinkArgs&, std::size_t, std::size_t, std::vector<BondBreak>&);
void links_avx512(const LinkArgs&, std::size_t, std::size_t, std::vector<BondBreak>&);
void pack_avx512(const double*, const double*, const double*, const double*, const double*, const double*, Hot*,
                 const std::uint32_t*, std::int64_t, std::int64_t);
void integrate_scalar(const IntegrateArgs&, std::int64_t, std::int64_t, double*, Reduce&);
void integrate_avx2(const IntegrateArgs&, std::int64_t, std::int64_t, double*, Reduce&);
void integrate_avx512(const IntegrateArgs&, std::int64_t, std::int64_t, double*, Reduce&);

/// The backend for simulation.backend ("auto": the widest this CPU runs). Throws InputError naming the
/// key when the name is unknown or the CPU lacks the instructions.
const Backend& select_backend(const std::string& name);

}  // namespace detail
}  // namespace pcc
