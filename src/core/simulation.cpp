// pcc_lab core: the DEM cycle. See simulation.hpp for the pipeline.
#include "pcc_lab/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "pcc_lab/contact_law.hpp"
#include "simd.hpp"  // private to the engine (src/core)

#ifdef PCC_SIMD_AVX512
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_pd(): false -Wmaybe-uninitialized alarms
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcc {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kTile = 256;  // particles per tile of the block pass (SIMD builds)
}  // namespace

Simulation::Simulation(const Config& cfg) : config(cfg) {
  params.thickness = cfg.sample.thickness;
  params.contact_modulus = cfg.material.contact_modulus;
  params.stiffness_ratio = cfg.material.stiffness_ratio;
  params.friction = cfg.material.friction;
  params.wall_modulus = cfg.material.wall_modulus;
  params.wall_friction = cfg.material.wall_friction;
  params.damping = cfg.simulation.damping;
  // walls: bottom (y = 0, normal +y), top (y = H, -y), left (x = 0, +x), right (x = W, -x)
  walls[kBottom].axis = 1; walls[kBottom].normal = +1; walls[kBottom].pos = 0;
  walls[kTop].axis = 1;    walls[kTop].normal = -1;    walls[kTop].pos = cfg.sample.height;
  walls[kLeft].axis = 0;   walls[kLeft].normal = +1;   walls[kLeft].pos = 0;
  walls[kRight].axis = 0;  walls[kRight].normal = -1;  walls[kRight].pos = cfg.sample.width;
  set_threads(cfg.simulation.threads);
}

void Simulation::set_threads(int n) {
#ifdef _OPENMP
  threads_ = n > 0 ? n : omp_get_num_procs();
#else
  threads_ = 1;
  (void)n;
#endif
  // the blocks, and hence every result, do not depend on the thread count (see rebuild_lists)
}

void Simulation::set_masses_from_radii() {
  const double rho = config.sample.density, t = params.thickness;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const double R = particles.r[k];
    particles.m[k] = rho * kPi * R * R * t;
    particles.I[k] = 0.5 * particles.m[k] * R * R;
  }
  need_rebuild_ = true;  // refreshes the inverse masses
}

void Simulation::update_lists() { rebuild_lists(); }

void Simulation::invalidate() {
  need_rebuild_ = true;
  bond_adj_dirty_ = true;
  search_.invalidate();
}

void Simulation::remove_particles(const std::vector<char>& keep) {
  auto map = particles.compact(keep);
  Bonds nb;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const int a = map[bonds.i[k]], b = map[bonds.j[k]];
    if (a < 0 || b < 0) continue;
    nb.i.push_back(a); nb.j.push_back(b);
    nb.rbar0.push_back(bonds.rbar0[k]); nb.damage.push_back(bonds.damage[k]);
    nb.rbar.push_back(bonds.rbar[k]); nb.area.push_back(bonds.area[k]); nb.inertia.push_back(bonds.inertia[k]);
    nb.kn.push_back(bonds.kn[k]); nb.ks.push_back(bonds.ks[k]);
    nb.fn.push_back(bonds.fn[k]); nb.fs.push_back(bonds.fs[k]); nb.mom.push_back(bonds.mom[k]);
    nb.sigma_c.push_back(bonds.sigma_c[k]); nb.tau_c.push_back(bonds.tau_c[k]);
    nb.intact.push_back(bonds.intact[k]); nb.mode.push_back(bonds.mode[k]);
  }
  bonds = std::move(nb);
  // pair indices are stale: drop history (only used during setup)
  pairs = PairList{};
  for (auto& w : walls) { w.cand.clear(); w.cand_fs.clear(); }
  invalidate();
}

void Simulation::sort_spatially() {
  const std::size_t n = particles.size();
  if (n == 0) return;
  double rmax = 0;
  for (double R : particles.r) rmax = std::max(rmax, R);
  std::vector<int> perm = spatial_order(particles, 2 * rmax);
  Particles q;
  q.resize(n);
  std::vector<int> inv(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int o = perm[k];
    inv[o] = static_cast<int>(k);
    q.x[k] = particles.x[o]; q.y[k] = particles.y[o]; q.vx[k] = particles.vx[o]; q.vy[k] = particles.vy[o];
    q.w[k] = particles.w[o]; q.theta[k] = particles.theta[o]; q.r[k] = particles.r[o];
    q.m[k] = particles.m[o]; q.I[k] = particles.I[o]; q.id[k] = particles.id[o];
  }
  particles = std::move(q);
  // remap bonds, keep i < j (swapping ends flips the sign of the moment, not of Fn/Fs), sort by (i, j)
  const std::size_t nbnd = bonds.size();
  std::vector<std::size_t> order(nbnd);
  for (std::size_t k = 0; k < nbnd; ++k) {
    int a = inv[bonds.i[k]], b = inv[bonds.j[k]];
    if (a > b) { std::swap(a, b); bonds.mom[k] = -bonds.mom[k]; }
    bonds.i[k] = a; bonds.j[k] = b;
  }
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return bonds.i[a] != bonds.i[b] ? bonds.i[a] < bonds.i[b] : bonds.j[a] < bonds.j[b];
  });
  Bonds nb = bonds;
  for (std::size_t k = 0; k < nbnd; ++k) {
    const std::size_t o = order[k];
    nb.i[k] = bonds.i[o]; nb.j[k] = bonds.j[o]; nb.rbar0[k] = bonds.rbar0[o]; nb.damage[k] = bonds.damage[o];
    nb.rbar[k] = bonds.rbar[o]; nb.area[k] = bonds.area[o]; nb.inertia[k] = bonds.inertia[o];
    nb.kn[k] = bonds.kn[o]; nb.ks[k] = bonds.ks[o]; nb.fn[k] = bonds.fn[o]; nb.fs[k] = bonds.fs[o];
    nb.mom[k] = bonds.mom[o]; nb.sigma_c[k] = bonds.sigma_c[o]; nb.tau_c[k] = bonds.tau_c[o];
    nb.intact[k] = bonds.intact[o]; nb.mode[k] = bonds.mode[o];
  }
  bonds = std::move(nb);
  pairs = PairList{};
  for (auto& w : walls) { w.cand.clear(); w.cand_fs.clear(); }
  invalidate();
}

// ---------------------------------------------------------------- time step
double Simulation::critical_timestep() {
  if (need_rebuild_ || !search_.valid(particles.size())) rebuild_lists();
  const std::size_t n = particles.size();
  std::vector<double> kt(n, 0.0), kr(n, 0.0);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs.i[k], b = pairs.j[k];
    const double kk = pairs.kn[k] + pairs.ks[k];
    kt[a] += kk; kt[b] += kk;
    kr[a] += pairs.ks[k] * particles.r[a] * particles.r[a];
    kr[b] += pairs.ks[k] * particles.r[b] * particles.r[b];
  }
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (!bonds.intact[k]) continue;
    const int a = bonds.i[k], b = bonds.j[k];
    const double knA = bonds.kn[k] * bonds.area[k], ksA = bonds.ks[k] * bonds.area[k];
    const double knI = bonds.kn[k] * bonds.inertia[k];
    kt[a] += knA + ksA; kt[b] += knA + ksA;
    kr[a] += knI + ksA * particles.r[a] * particles.r[a];
    kr[b] += knI + ksA * particles.r[b] * particles.r[b];
  }
  const double kw = wall_kn(params.thickness, params.wall_modulus);
  for (const auto& w : walls) {
    if (!w.active) continue;
    for (auto c : w.cand) {
      kt[c] += kw + kw / params.stiffness_ratio;
      kr[c] += kw / params.stiffness_ratio * particles.r[c] * particles.r[c];
    }
  }
  double dtc = 1e30;
  for (std::size_t k = 0; k < n; ++k) {
    if (kt[k] > 0) dtc = std::min(dtc, std::sqrt(particles.m[k] / kt[k]));
    if (kr[k] > 0) dtc = std::min(dtc, std::sqrt(particles.I[k] / kr[k]));
  }
  if (dtc == 1e30) {  // nothing touches anything: use a single contact's stiffness
    const double k = contact_kn(config.sample.rmin, config.sample.rmin, params.thickness, params.contact_modulus);
    const double m = config.sample.density * kPi * config.sample.rmin * config.sample.rmin * params.thickness;
    dtc = std::sqrt(m / (2 * k));
  }
  return config.simulation.timestep_safety * dtc;
}

void Simulation::update_timestep() {
  if (config.simulation.density_scaling) {
    // every particle gets the mass that makes its own critical step equal to dt/safety
    if (need_rebuild_ || !search_.valid(particles.size())) rebuild_lists();
    const double target = config.simulation.timestep > 0 ? config.simulation.timestep : critical_timestep() * 4.0;
    const double s = target / config.simulation.timestep_safety;
    // scale each mass up to at least 2*k*s^2 (only ever increases masses)
    const std::size_t n = particles.size();
    std::vector<double> kt(n, 0.0);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      kt[pairs.i[k]] += pairs.kn[k] + pairs.ks[k];
      kt[pairs.j[k]] += pairs.kn[k] + pairs.ks[k];
    }
    for (std::size_t k = 0; k < bonds.size(); ++k) {
      if (!bonds.intact[k]) continue;
      const double kk = (bonds.kn[k] + bonds.ks[k]) * bonds.area[k];
      kt[bonds.i[k]] += kk;
      kt[bonds.j[k]] += kk;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const double mreq = 2.0 * kt[k] * s * s;  // margin 2 for rotation and walls
      if (particles.m[k] < mreq) {
        const double f = mreq / particles.m[k];
        particles.m[k] *= f;
        particles.I[k] *= f;
      }
    }
    dt = target;
    need_rebuild_ = true;
    return;
  }
  dt = config.simulation.timestep > 0 ? config.simulation.timestep : critical_timestep();
}

// ---------------------------------------------------------------- lists
int block_count(std::size_t particles, int configured) {
  if (configured > 0) return configured;
  // the largest power of two <= N/4096, at most 16: about 4 k particles (a few cache-sized tiles) per
  // block; powers of two share out evenly over 2, 4, 8 or 16 threads
  int b = 1;
  while (b < 16 && static_cast<std::size_t>(2 * b) * 4096 <= particles) b *= 2;
  return b;
}

namespace {
/// Split items (i < j) over particle blocks [bstart[b], bstart[b+1]): an item whose both ends lie in
/// block b goes to that block's list, any other item to the boundary list (handled serially).
void partition_items(const std::vector<std::int32_t>& ii, const std::vector<std::int32_t>& jj,
                     const std::vector<std::int64_t>& bstart, std::vector<std::vector<std::int32_t>>& blocks,
                     std::vector<std::int32_t>& boundary) {
  const int nb = static_cast<int>(bstart.size()) - 1;
  blocks.assign(nb, {});
  boundary.clear();
  auto block_of = [&](std::int64_t p) {
    int b = static_cast<int>(std::upper_bound(bstart.begin(), bstart.end(), p) - bstart.begin()) - 1;
    return std::min(std::max(b, 0), nb - 1);
  };
  for (std::size_t k = 0; k < ii.size(); ++k) {
    const int a = block_of(ii[k]), b = block_of(jj[k]);
    if (a == b) blocks[a].push_back(static_cast<std::int32_t>(k));
    else boundary.push_back(static_cast<std::int32_t>(k));
  }
}
}  // namespace

void Simulation::rebuild_lists() {
  const double skin = config.simulation.skin * config.sample.rmin;
  search_.rebuild(particles, skin, pairs);
  const std::size_t np = pairs.size();
  pairs.kn.resize(np);
  pairs.ks.resize(np);
  for (std::size_t k = 0; k < np; ++k) {
    pairs.kn[k] = contact_kn(particles.r[pairs.i[k]], particles.r[pairs.j[k]], params.thickness, params.contact_modulus);
    pairs.ks[k] = pairs.kn[k] / params.stiffness_ratio;
  }
  // wall candidates: particles within R + skin of the wall line; carry shear history
  for (int wi = 0; wi < 4; ++wi) {
    Wall& w = walls[wi];
    std::vector<std::int32_t> cand;
    std::vector<double> cfs;
    std::size_t old = 0;
    if (w.active) {
      const auto& c = w.axis == 0 ? particles.x : particles.y;
      for (std::size_t k = 0; k < particles.size(); ++k) {
        const double dist = w.normal * (c[k] - w.pos);
        if (dist < particles.r[k] + skin) {
          cand.push_back(static_cast<std::int32_t>(k));
          while (old < w.cand.size() && w.cand[old] < static_cast<std::int32_t>(k)) ++old;
          cfs.push_back(old < w.cand.size() && w.cand[old] == static_cast<std::int32_t>(k) ? w.cand_fs[old] : 0.0);
        }
      }
    }
    w.cand = std::move(cand);
    w.cand_fs = std::move(cfs);
    wall_pos0_[wi] = w.pos;
  }
  wall_moved_ = 0;
  derive_lists();
}

void Simulation::derive_lists() {
  // particle blocks: contiguous index ranges (spatial strips after sort_spatially). Their number is a
  // function of the particle count (or simulation.blocks), never of the thread count: the threads share
  // the blocks, and every particle sums its forces in the same order on 1 or N threads.
  const std::int64_t n = static_cast<std::int64_t>(particles.size());
  nblk_ = block_count(n, config.simulation.blocks);
  block_start_.assign(nblk_ + 1, 0);
  for (int b = 0; b <= nblk_; ++b) block_start_[b] = n * b / nblk_;
  block_events_.assign(nblk_ + 1, {});
  red_.assign(nblk_, Red{});
  wall_part_.assign(nblk_, {});
  partition_items(pairs.i, pairs.j, block_start_, pair_blocks_, pair_boundary_);
  // bonds: block split and the per-bond constants of the hot loop (kbar_n*A, kbar_s*A, kbar_n*I, 1/A, Rbar/I)
  partition_items(bonds.i, bonds.j, block_start_, bond_blocks_, bond_boundary_);
#ifdef PCC_SIMD_AVX512
  bcoef_.clear();  // the SIMD loop keeps its constants in link_chunks_
#else
  const std::size_t nb = bonds.size();
  bcoef_.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    BondCoef& c = bcoef_[k];
    c.knA = bonds.kn[k] * bonds.area[k];
    c.ksA = bonds.ks[k] * bonds.area[k];
    c.knI = bonds.kn[k] * bonds.inertia[k];
    c.inv_area = 1.0 / bonds.area[k];
    c.r_over_I = bonds.rbar[k] / bonds.inertia[k];
    c.sigma_c = bonds.sigma_c[k];
    c.tau_c = bonds.tau_c[k];
  }
#endif
  build_chunks();  // also sizes hot_, acc_ (zeroed) and slot_
  // inverse masses for the integrator
  inv_m_.resize(particles.size());
  inv_I_.resize(particles.size());
  for (std::size_t k = 0; k < particles.size(); ++k) {
    inv_m_[k] = 1.0 / particles.m[k];
    inv_I_[k] = 1.0 / particles.I[k];
  }
  bond_adj_dirty_ = false;
  need_rebuild_ = false;
}

Simulation::EngineState Simulation::engine_state() const {
  EngineState st;
  st.skin = search_.skin();
  st.x0 = search_.x0();
  st.y0 = search_.y0();
  st.r0 = search_.r0();
  st.builds = search_.builds();
  st.wall_pos0 = wall_pos0_;
  st.wall_moved = wall_moved_;
  st.max_disp2 = max_disp2_;
  st.max_v2 = max_v2_;
  st.need_rebuild = need_rebuild_ || bond_adj_dirty_;
  return st;
}

void Simulation::restore_engine_state(const EngineState& st) {
  const std::size_t n = particles.size();
  if (st.x0.size() != n || st.y0.size() != n || st.r0.size() != n || pairs.kn.size() != pairs.size() ||
      pairs.ks.size() != pairs.size() || pairs.fs.size() != pairs.size() || pairs.fn.size() != pairs.size())
    throw InputError("checkpoint: engine state does not match the particles and pairs");
  search_.restore(st.skin, st.x0, st.y0, st.r0, st.builds);
  wall_pos0_ = st.wall_pos0;
  // the loop structures of the lists in force (a broken bond's link is dropped: it carried only zeros)
  derive_lists();
  wall_moved_ = st.wall_moved;
  max_disp2_ = st.max_disp2;
  max_v2_ = st.max_v2;
  need_rebuild_ = st.need_rebuild;
}

// ---------------------------------------------------------------- the cycle
void Simulation::step() {
  if (bond_adj_dirty_ || !search_.valid(particles.size()) ||
      block_start_.size() != static_cast<std::size_t>(block_count(particles.size(), config.simulation.blocks) + 1) ||
      block_start_.back() != static_cast<std::int64_t>(particles.size()))
    need_rebuild_ = true;
  stage_neighbors();       // 1. neighbour search (Verlet list rebuild when a particle moved skin/2)
#pragma omp parallel num_threads(threads_)
  {
    stage_block_forces();  // per block: packed state, 2. contacts and 3. bonds, 4. walls, 5. integration
    stage_boundary();      // serially: the boundary items, crack events, wall sums
    stage_integrate();     // per block: 5. integration of the rest; then 6. wall motion
  }
  ++step_count;
  time += dt;
  check_blowup();
  if (on_step) on_step(*this);
}

void Simulation::stage_neighbors() {
  if (need_rebuild_) rebuild_lists();
}

// Contacts and bonds: each thread owns one block of particles and the items (pairs, bonds) whose both
// ends lie in it; it computes their forces and adds them to its particles' resultants directly. Items
// that cross blocks follow serially. The hot loops read a packed copy of the particle state (one cache
// line per particle) made during the cycle, and accumulate into packed resultants.
//
// AVX-512 builds walk each block tile by tile (see Tile): the packed state, the resultants and the
// particle arrays of a tile stay in cache from the packing to the integration.
void Simulation::stage_block_forces() {
  const int nblk = nblk_;
#pragma omp for schedule(static)
  for (int blk = 0; blk < nblk; ++blk) {
    block_events_[blk].clear();
    red_[blk] = Red{};
    auto& ws = wall_part_[blk];
    ws = {};
#ifdef PCC_SIMD_AVX512
    const std::int64_t e0 = early_[2 * blk], e1 = early_[2 * blk + 1];
    std::int64_t packed = block_start_[blk];
    for (const Tile& t : tiles_[blk]) {
      if (t.pack_hi > packed) {
        pack_range(packed, t.pack_hi);
        packed = t.pack_hi;
      }
      links_simd(blk, t.c0, t.c1, block_events_[blk]);
      for (int w = 0; w < 4; ++w)
        if (t.w1[w] > t.w0[w] && walls[w].active) walls_range(w, t.w0[w], t.w1[w], ws[w]);
      const std::int64_t i0 = std::max(t.p0, e0), i1 = std::min(t.p1, e1);
      if (i1 > i0) integrate_range(i0, i1, red_[blk]);
    }
#else
    pack_range(block_start_[blk], block_start_[blk + 1]);
    contacts_kernel(pair_blocks_[blk]);
    bonds_kernel(bond_blocks_[blk], block_events_[blk]);
#endif
  }
}

void Simulation::pack_range(std::int64_t p0, std::int64_t p1) {
  const double* __restrict x = particles.x.data();
  const double* __restrict y = particles.y.data();
  const double* __restrict vx = particles.vx.data();
  const double* __restrict vy = particles.vy.data();
  const double* __restrict w = particles.w.data();
  const double* __restrict r = particles.r.data();
  Hot* __restrict hb = hot_.data();
  const std::uint32_t* __restrict slot = slot_.data();
  std::int64_t p = p0;
#ifdef PCC_SIMD_AVX512
  // 8 particles with consecutive slots: 6 rows -> 8 records (8x8 transpose, two zero rows), one aligned
  // line store each
  for (; p + 8 <= p1; p += 8) {
    if (slot[p + 7] != slot[p] + 7) {  // ring wrap or the start of the waiting particles
      for (std::int64_t q = p; q < p + 8; ++q) {
        Hot& o = hb[slot[q]];
        o.x = x[q]; o.y = y[q]; o.vx = vx[q]; o.vy = vy[q]; o.w = w[q]; o.r = r[q]; o.pad0 = 0; o.pad1 = 0;
      }
      continue;
    }
    Hot* __restrict h = hb + slot[p] - p;
    const __m512d z = _mm512_setzero_pd();
    const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    const __m512d X = _mm512_loadu_pd(x + p), Y = _mm512_loadu_pd(y + p), VX = _mm512_loadu_pd(vx + p),
                  VY = _mm512_loadu_pd(vy + p), W = _mm512_loadu_pd(w + p), R = _mm512_loadu_pd(r + p);
    const __m512d a0 = _mm512_unpacklo_pd(X, Y), a1 = _mm512_unpackhi_pd(X, Y);  // x y of 0 2 4 6 / 1 3 5 7
    const __m512d b0 = _mm512_unpacklo_pd(VX, VY), b1 = _mm512_unpackhi_pd(VX, VY);
    const __m512d c0 = _mm512_unpacklo_pd(W, R), c1 = _mm512_unpackhi_pd(W, R);
    // (x y vx vy) of lanes 0,4 / 2,6 / 1,5 / 3,7
    const __m512d q04 = _mm512_permutex2var_pd(a0, lo, b0), q26 = _mm512_permutex2var_pd(a0, hi, b0);
    const __m512d q15 = _mm512_permutex2var_pd(a1, lo, b1), q37 = _mm512_permutex2var_pd(a1, hi, b1);
    // (w r 0 0) of lanes 0,4 / 2,6 / 1,5 / 3,7
    const __m512d s04 = _mm512_permutex2var_pd(c0, lo, z), s26 = _mm512_permutex2var_pd(c0, hi, z);
    const __m512d s15 = _mm512_permutex2var_pd(c1, lo, z), s37 = _mm512_permutex2var_pd(c1, hi, z);
    _mm512_store_pd(&h[p + 0].x, _mm512_shuffle_f64x2(q04, s04, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_store_pd(&h[p + 4].x, _mm512_shuffle_f64x2(q04, s04, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm512_store_pd(&h[p + 1].x, _mm512_shuffle_f64x2(q15, s15, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_store_pd(&h[p + 5].x, _mm512_shuffle_f64x2(q15, s15, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm512_store_pd(&h[p + 2].x, _mm512_shuffle_f64x2(q26, s26, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_store_pd(&h[p + 6].x, _mm512_shuffle_f64x2(q26, s26, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm512_store_pd(&h[p + 3].x, _mm512_shuffle_f64x2(q37, s37, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_store_pd(&h[p + 7].x, _mm512_shuffle_f64x2(q37, s37, _MM_SHUFFLE(3, 2, 3, 2)));
  }
#endif
  for (; p < p1; ++p) {
    Hot& o = hb[slot[p]];
    o.x = x[p]; o.y = y[p]; o.vx = vx[p]; o.vy = vy[p]; o.w = w[p]; o.r = r[p]; o.pad0 = 0; o.pad1 = 0;
  }
}

void Simulation::contacts_kernel(const std::vector<std::int32_t>& items) {
  const Hot* __restrict P = hot_.data();
  Acc* __restrict F = acc_.data();
  const std::int32_t* __restrict pi = pairs.i.data();
  const std::int32_t* __restrict pj = pairs.j.data();
  double* __restrict pfs = pairs.fs.data();
  double* __restrict pfn = pairs.fn.data();
  const double* __restrict kn = pairs.kn.data();
  const double* __restrict ks = pairs.ks.data();
  const double mu = params.friction, h = dt;
  for (const std::int32_t k : items) {
    const int a = pi[k], b = pj[k];
    const Hot& A = P[a];
    const Hot& B = P[b];
    const double dx = B.x - A.x, dy = B.y - A.y;
    const double d2 = dx * dx + dy * dy;
    const double rs = A.r + B.r;
    if (d2 >= rs * rs) {
      pfs[k] = 0;
      pfn[k] = 0;
      continue;
    }
    const double d = std::sqrt(std::max(d2, 1e-300));
    const PairKinematics kin = pair_kinematics(dx, dy, d, A.r, B.r, B.vx - A.vx, B.vy - A.vy, A.w, B.w);
    double fn, fs = pfs[k];
    linear_contact(kin.overlap, kin.vs, h, kn[k], ks[k], mu, fn, fs);  // contact_law.hpp
    pfs[k] = fs;
    pfn[k] = fn;
    const double fxj = fn * kin.nx - fs * kin.ny, fyj = fn * kin.ny + fs * kin.nx;
    F[a].fx -= fxj; F[a].fy -= fyj; F[a].mz -= kin.ri * fs;
    F[b].fx += fxj; F[b].fy += fyj; F[b].mz -= kin.rj * fs;
  }
}

// Parallel bonds: P&C 2004 Eq. 3-6, the law of parallel_bond() in contact_law.hpp with the per-bond
// products precomputed: dFn = -kbar_n*A*vn*dt, dFs = -kbar_s*A*vs*dt, dM = -kbar_n*I*dw*dt;
// sigma_max = -Fn/A + |M|*Rbar/I >= sigma_c -> tensile, else tau_max = |Fs|/A >= tau_c -> shear.
void Simulation::bonds_kernel(const std::vector<std::int32_t>& items, std::vector<CrackEvent>& events) {
  const Hot* __restrict P = hot_.data();
  Acc* __restrict F = acc_.data();
  const std::int32_t* __restrict bi = bonds.i.data();
  const std::int32_t* __restrict bj = bonds.j.data();
  const std::uint8_t* __restrict intact = bonds.intact.data();
  double* __restrict bfn = bonds.fn.data();
  double* __restrict bfs = bonds.fs.data();
  double* __restrict bmom = bonds.mom.data();
  const BondCoef* __restrict coef = bcoef_.data();
  const double h = dt;
  for (const std::int32_t k : items) {
    if (!intact[k]) continue;
    const int a = bi[k], b = bj[k];
    const Hot& A = P[a];
    const Hot& B = P[b];
    const double dx = B.x - A.x, dy = B.y - A.y;
    const double d = std::sqrt(std::max(dx * dx + dy * dy, 1e-300));
    const PairKinematics kin = pair_kinematics(dx, dy, d, A.r, B.r, B.vx - A.vx, B.vy - A.vy, A.w, B.w);
    const BondCoef& c = coef[k];
    const double fn = bfn[k] - c.knA * kin.vn * h;
    const double fs = bfs[k] - c.ksA * kin.vs * h;
    const double mom = bmom[k] - c.knI * kin.dw * h;
    const double sigma_max = -fn * c.inv_area + std::fabs(mom) * c.r_over_I;
    const double tau_max = std::fabs(fs) * c.inv_area;
    if (__builtin_expect(sigma_max >= c.sigma_c || tau_max >= c.tau_c, 0)) {
      record_break(k, sigma_max >= c.sigma_c ? CrackMode::tensile : CrackMode::shear, events);
      continue;  // a broken bond carries nothing from this step on; the linear contact remains
    }
    bfn[k] = fn; bfs[k] = fs; bmom[k] = mom;
    const double fxj = fn * kin.nx - fs * kin.ny, fyj = fn * kin.ny + fs * kin.nx;
    F[a].fx -= fxj; F[a].fy -= fyj; F[a].mz -= kin.ri * fs + mom;
    F[b].fx += fxj; F[b].fy += fyj; F[b].mz += mom - kin.rj * fs;
  }
}

// ---------------------------------------------------------------- SIMD force loop (AVX-512)
// The laws of contacts_kernel and bonds_kernel, 8 links at a time (one link per lane); a bonded pair's
// contact and bond share its kinematics. The resultants are added lane by lane in link order, so every
// particle still sums its forces in a fixed order.
void Simulation::build_chunks() {
#ifdef PCC_SIMD_AVX512
  const int nblk = nblk_ + 1;  // blocks, then the boundary
  link_chunks_.assign(nblk, {});
  link_cold_.assign(nblk, {});
  tiles_.assign(nblk_, {});
  // the listed pair of each intact bond (i < j): the pairs grouped by first particle (the list is in
  // (i, j) order; any other order is sorted here first)
  const std::size_t np = pairs.size(), nbd = bonds.size(), npart = particles.size();
  std::vector<std::int32_t> porder(np);
  std::iota(porder.begin(), porder.end(), 0);
  auto pless = [&](std::int32_t p, std::int32_t q) {
    return pairs.i[p] != pairs.i[q] ? pairs.i[p] < pairs.i[q] : pairs.j[p] < pairs.j[q];
  };
  if (!std::is_sorted(porder.begin(), porder.end(), pless)) std::stable_sort(porder.begin(), porder.end(), pless);
  std::vector<std::int32_t> pstart(npart + 1, 0);
  for (std::size_t q = 0; q < np; ++q) ++pstart[pairs.i[porder[q]] + 1];
  for (std::size_t p = 0; p < npart; ++p) pstart[p + 1] += pstart[p];
  std::vector<std::int32_t> pair_bond(np, -1);
  std::vector<char> bond_listed(nbd, 0);
  for (std::size_t k = 0; k < nbd; ++k) {
    if (!bonds.intact[k]) continue;  // a broken bond never heals: its pair is a contact only
    const std::int32_t i = bonds.i[k], j = bonds.j[k];
    if (i >= j) continue;
    for (std::int32_t q = pstart[i]; q < pstart[i + 1]; ++q) {
      const std::int32_t p = porder[q];
      if (pairs.j[p] != j) continue;
      if (pair_bond[p] < 0) {
        pair_bond[p] = static_cast<std::int32_t>(k);
        bond_listed[k] = 1;
      }
      break;
    }
  }
  struct Link { std::int32_t i, j, kp, kb; };
  std::vector<Link> links;
  for (int blk = 0; blk < nblk; ++blk) {
    const auto& pit = blk < nblk_ ? pair_blocks_[blk] : pair_boundary_;
    const auto& bit = blk < nblk_ ? bond_blocks_[blk] : bond_boundary_;
    links.clear();
    for (const std::int32_t p : pit) links.push_back({pairs.i[p], pairs.j[p], p, pair_bond[p]});
    for (const std::int32_t k : bit)
      if (bonds.intact[k] && !bond_listed[k])
        links.push_back({std::min(bonds.i[k], bonds.j[k]), std::max(bonds.i[k], bonds.j[k]), -1, k});
    // order of the first particle (stable: a fixed order)
    auto lless = [](const Link& u, const Link& v) { return u.i < v.i; };
    if (!std::is_sorted(links.begin(), links.end(), lless)) std::stable_sort(links.begin(), links.end(), lless);
    auto& H = link_chunks_[blk];
    auto& Cc = link_cold_[blk];
    const std::size_t ntile = blk < nblk_ ? static_cast<std::size_t>((block_start_[blk + 1] - block_start_[blk]) / kTile + 1) : 1;
    H.reserve(links.size() / 8 + ntile + 1);
    Cc.reserve(links.size() / 8 + ntile + 1);
    // one chunk of the links [l0, l0 + n), n <= 8
    auto emit = [&](std::size_t l0, int n) {
      H.emplace_back();
      Cc.emplace_back();
      LinkChunk& ch = H.back();
      LinkCold& cc = Cc.back();
      ch = LinkChunk{};
      cc = LinkCold{};
      ch.n = static_cast<std::uint32_t>(n);
      ch.kp0 = ch.kb0 = -1;
      ch.pcompact = ch.bcompact = 1;
      double ia_max = 0, roi_max = 0, sc_min = std::numeric_limits<double>::infinity(), tc_min = sc_min;
      int np_l = 0, nb_l = 0;
      for (int l = 0; l < 8; ++l) {
        const Link& L = links[l0 + (l < n ? l : 0)];  // padding lanes: copies of lane 0, masked off
        // a bond-only link keeps its bond's orientation
        const std::int32_t a = L.kp >= 0 ? L.i : bonds.i[L.kb], b = L.kp >= 0 ? L.j : bonds.j[L.kb];
        ch.a8[l] = static_cast<std::uint32_t>(a) * 8u;
        ch.b8[l] = static_cast<std::uint32_t>(b) * 8u;
        cc.kp[l] = L.kp >= 0 ? L.kp : 0;
        cc.kb[l] = L.kb >= 0 ? L.kb : 0;
        ch.kn[l] = L.kp >= 0 ? pairs.kn[L.kp] : 0.0;
        ch.ks[l] = L.kp >= 0 ? pairs.ks[L.kp] : 0.0;
        if (L.kb >= 0) {
          const std::int32_t k = L.kb;
          ch.knA[l] = bonds.kn[k] * bonds.area[k];
          ch.ksA[l] = bonds.ks[k] * bonds.area[k];
          ch.knI[l] = bonds.kn[k] * bonds.inertia[k];
          cc.ia[l] = 1.0 / bonds.area[k];
          cc.roi[l] = bonds.rbar[k] / bonds.inertia[k];
          cc.sc[l] = bonds.sigma_c[k];
          cc.tc[l] = bonds.tau_c[k];
        }
        if (l >= n) continue;
        if (L.kp >= 0) {
          ch.pmask |= 1u << l;
          if (np_l == 0) ch.kp0 = L.kp;
          else if (L.kp != ch.kp0 + np_l) ch.pcompact = 0;
          ++np_l;
        }
        if (L.kb >= 0) {
          ch.bmask |= 1u << l;
          if (nb_l == 0) ch.kb0 = L.kb;
          else if (L.kb != ch.kb0 + nb_l) ch.bcompact = 0;
          ++nb_l;
          ia_max = std::max(ia_max, cc.ia[l]);
          roi_max = std::max(roi_max, cc.roi[l]);
          sc_min = std::min(sc_min, cc.sc[l]);
          tc_min = std::min(tc_min, cc.tc[l]);
        }
      }
      // Breakage limits. With |M| <= mom_lim and -Fn <= -fn_lim each term of sigma_max = -Fn/A +
      // |M|*Rbar/I stays below (1 - 1e-9)*sigma_c/2 (every lane: 1/A <= ia_max, Rbar/I <= roi_max,
      // sigma_c >= sc_min), and |Fs| <= fs_lim keeps tau_max = |Fs|/A below (1 - 1e-9)*tau_c: the
      // rounding of the exact check (~1e-16) cannot reach the strengths. Limits that are not plain
      // positive numbers (no bond lane, odd values) send the bond lanes to the exact check.
      const double shrink = 1.0 - 1e-9;
      ch.mom_lim = ch.fs_lim = -1.0;
      ch.fn_lim = std::numeric_limits<double>::infinity();
      if (nb_l > 0 && ia_max > 0 && roi_max > 0 && ia_max < 1e300 && roi_max < 1e300 && sc_min > 0 && tc_min > 0) {
        ch.mom_lim = 0.5 * sc_min / roi_max * shrink;
        ch.fn_lim = -(0.5 * sc_min / ia_max * shrink);
        ch.fs_lim = tc_min / ia_max * shrink;
      }
    };
    auto emit_range = [&](std::size_t l0, std::size_t l1) {
      for (std::size_t l = l0; l < l1; l += 8) emit(l, static_cast<int>(std::min<std::size_t>(8, l1 - l)));
    };
    if (blk == nblk_) {  // boundary: one run
      emit_range(0, links.size());
      continue;
    }
    // tiles of kTile particles; chunks never straddle two tiles
    const std::int64_t P0 = block_start_[blk], P1 = block_start_[blk + 1];
    std::size_t l = 0;
    std::int64_t reach = P0;
    for (std::int64_t t0 = P0; t0 < P1; t0 += kTile) {
      Tile t;
      t.p0 = t0;
      t.p1 = std::min(P1, t0 + kTile);
      t.c0 = static_cast<std::int32_t>(H.size());
      const std::size_t lb = l;
      while (l < links.size() && links[l].i < t.p1) {
        const Link& L = links[l];
        const std::int32_t a = L.kp >= 0 ? L.i : bonds.i[L.kb], b = L.kp >= 0 ? L.j : bonds.j[L.kb];
        reach = std::max<std::int64_t>(reach, std::max(a, b) + 1);
        ++l;
      }
      emit_range(lb, l);
      t.c1 = static_cast<std::int32_t>(H.size());
      reach = std::max(reach, t.p1);
      t.pack_hi = std::min(P1, reach);
      for (int w = 0; w < 4; ++w) {
        const auto& cand = walls[w].cand;
        t.w0[w] = static_cast<std::int32_t>(std::lower_bound(cand.begin(), cand.end(), t.p0) - cand.begin());
        t.w1[w] = static_cast<std::int32_t>(std::lower_bound(cand.begin(), cand.end(), t.p1) - cand.begin());
      }
      tiles_[blk].push_back(t);
    }
  }
  // particles that boundary links touch wait for them; the longest run of the others is integrated
  // during the block pass
  std::vector<char> late(particles.size(), 0);
  for (const LinkChunk& ch : link_chunks_[nblk_])
    for (std::uint32_t q = 0; q < ch.n; ++q) {
      late[ch.a8[q] / 8] = 1;
      late[ch.b8[q] / 8] = 1;
    }
  early_.assign(2 * nblk_, 0);
  for (int blk = 0; blk < nblk_; ++blk) {
    const std::int64_t P0 = block_start_[blk], P1 = block_start_[blk + 1];
    std::int64_t best0 = P0, best1 = P0;
    for (std::int64_t p = P0; p < P1;) {
      if (late[p]) { ++p; continue; }
      std::int64_t q = p;
      while (q < P1 && !late[q]) ++q;
      if (q - p > best1 - best0) { best0 = p; best1 = q; }
      p = q;
    }
    early_[2 * blk] = best0;
    early_[2 * blk + 1] = best1;
  }
  // record slots: a ring for the tiles in flight (a tile's links reach from its first particle up to
  // its pack_hi), then the particles integrated after the boundary items
  std::int64_t win = 8;
  for (const auto& tb : tiles_)
    for (const Tile& t : tb) win = std::max(win, t.pack_hi - t.p0);
  ring_ = 8;
  while (ring_ < win) ring_ *= 2;
  const std::size_t n = particles.size();
  slot_.resize(n);
  const std::int64_t nring = nblk_ * ring_;  // one ring per block
  std::uint32_t nlate = 0;
  for (int blk = 0; blk < nblk_; ++blk)
    for (std::int64_t p = block_start_[blk]; p < block_start_[blk + 1]; ++p) {
      const bool early = p >= early_[2 * blk] && p < early_[2 * blk + 1];
      slot_[p] = early ? static_cast<std::uint32_t>(blk * ring_ + (p & (ring_ - 1)))
                       : static_cast<std::uint32_t>(nring) + nlate++;
    }
  for (auto& H : link_chunks_)
    for (LinkChunk& ch : H)
      for (int l = 0; l < 8; ++l) {
        ch.a8[l] = slot_[ch.a8[l] / 8] * 8u;
        ch.b8[l] = slot_[ch.b8[l] / 8] * 8u;
      }
  hot_.assign(static_cast<std::size_t>(nring) + nlate, Hot{0, 0, 0, 0, 0, 0, 0, 0});
  acc_.assign(static_cast<std::size_t>(nring) + nlate, Acc{0, 0, 0, 0});  // the cycle keeps it zero
#else
  const std::size_t n = particles.size();
  slot_.resize(n);
  std::iota(slot_.begin(), slot_.end(), 0u);
  hot_.resize(n);
  acc_.assign(n, Acc{0, 0, 0, 0});  // the cycle keeps it zero between steps
#endif
}

#ifdef PCC_SIMD_AVX512
void Simulation::links_simd(int blk, std::size_t c0, std::size_t c1, std::vector<CrackEvent>& events) {
  using namespace simd;
  static_assert(sizeof(Hot) == 64 && sizeof(Acc) == 32, "packed records");
  const std::vector<LinkChunk>& H = link_chunks_[blk];
  const LinkCold* __restrict cold = link_cold_[blk].data();
  const double* __restrict P = &hot_.data()->x;
  double* __restrict F = &acc_.data()->fx;
  double* __restrict pfs = pairs.fs.data();
  double* __restrict pfn = pairs.fn.data();
  const std::uint8_t* __restrict intact = bonds.intact.data();
  double* __restrict bfn = bonds.fn.data();
  double* __restrict bfs = bonds.fs.data();
  double* __restrict bmom = bonds.mom.data();
  const std::int64_t nbd = static_cast<std::int64_t>(bonds.size());
  const __m512d h = _mm512_set1_pd(dt), mu = _mm512_set1_pd(params.friction);
  const __m512d tiny = _mm512_set1_pd(1e-300), half = _mm512_set1_pd(0.5), one = _mm512_set1_pd(1.0);
  const __m512d zero = _mm512_setzero_pd(), sign = _mm512_set1_pd(-0.0);
  LaneRecords rec;
  // Two stages, software-pipelined: the kinematics of chunk c+1 (loads, square root, division: long
  // latencies) are issued before the laws and the scatter of chunk c. front() only reads (packed
  // state, intact flags of its own bonds), so the order of every write is unchanged.
  struct Front {
    __m512d nx, ny, ov, ri, rj, vs, vn, dw;
    unsigned lb, touch;
  };
  auto front = [&](std::size_t c, Front& f) __attribute__((always_inline)) {
    const LinkChunk& C = H[c];
    const unsigned pm = C.pmask, bm = C.bmask;
    // bonds still intact
    unsigned lb = 0;
    if (bm) {
      if (C.bcompact) {
        const unsigned m = static_cast<unsigned>(__builtin_popcount(bm));
        unsigned bits = 0;
        if (C.kb0 + 8 <= nbd) bits = nonzero_bytes8(intact + C.kb0) & ((1u << m) - 1);
        else
          for (unsigned q = 0; q < m; ++q) bits |= static_cast<unsigned>(intact[C.kb0 + q] != 0) << q;
        lb = _pdep_u32(bits, bm);
      } else {
        for (int l = 0; l < 8; ++l)
          if ((bm >> l) & 1u) lb |= static_cast<unsigned>(intact[cold[c].kb[l]] != 0) << l;
      }
    }
    const PairRows r = load_pairs(P, C.a8, C.b8);
    const __m512d d2 = _mm512_fmadd_pd(r.dx, r.dx, _mm512_mul_pd(r.dy, r.dy));
    const __m512d rs = _mm512_add_pd(r.ra, r.rb);
    // contacts_kernel: a pair is out of contact when d2 >= (Ri+Rj)^2
    f.touch = _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(pm), d2, _mm512_mul_pd(rs, rs), _CMP_NGE_UQ);
    f.lb = lb;
    if (!(f.touch | lb)) return;
    // pair_kinematics()
    const __m512d d = _mm512_sqrt_pd(_mm512_max_pd(tiny, d2));  // std::max(d2, 1e-300)
    const __m512d inv = _mm512_div_pd(one, d);
    f.nx = _mm512_mul_pd(r.dx, inv);
    f.ny = _mm512_mul_pd(r.dy, inv);
    f.ov = _mm512_sub_pd(rs, d);
    f.ri = _mm512_fnmadd_pd(half, f.ov, r.ra);
    f.rj = _mm512_fnmadd_pd(half, f.ov, r.rb);
    __m512d vs = _mm512_fmsub_pd(r.dvy, f.nx, _mm512_mul_pd(r.dvx, f.ny));
    vs = _mm512_fnmadd_pd(r.wb, f.rj, vs);
    f.vs = _mm512_fnmadd_pd(r.wa, f.ri, vs);
    f.vn = _mm512_fmadd_pd(r.dvx, f.nx, _mm512_mul_pd(r.dvy, f.ny));
    f.dw = _mm512_sub_pd(r.wb, r.wa);
  };
  auto back = [&](std::size_t c, const Front& f) __attribute__((always_inline)) {
    const LinkChunk& C = H[c];
    const unsigned pm = C.pmask, bm = C.bmask, touch = f.touch, lb = f.lb;
    if (!(touch | lb)) {
      if (pm) {
        store_state(pfs, pm, C.kp0, C.pcompact, cold[c].kp, zero);
        store_state(pfn, pm, C.kp0, C.pcompact, cold[c].kp, zero);
      }
      return;
    }
    const __m512d nx = f.nx, ny = f.ny, ov = f.ov, ri = f.ri, rj = f.rj, vs = f.vs;
    // linear_contact(): in contact unless overlap <= 0; Fn = kn*overlap, Fs -= ks*vs*dt, |Fs| <= mu*Fn
    __m512d fnt = zero, fst = zero, mom = zero;  // link totals: normal, shear force, bond moment
    unsigned on = 0;
    if (pm) {
      on = _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(touch), ov, zero, _CMP_NLE_UQ);
      const __m512d fs0 = load_state(pfs, pm, C.kp0, C.pcompact, cold[c].kp);
      const __m512d fn = _mm512_maskz_mul_pd(static_cast<__mmask8>(on), _mm512_load_pd(C.kn), ov);
      __m512d fs = _mm512_fnmadd_pd(_mm512_mul_pd(_mm512_load_pd(C.ks), vs), h, fs0);
      const __m512d fmax = _mm512_mul_pd(mu, fn);
      const __mmask8 slip = _mm512_cmp_pd_mask(_mm512_abs_pd(fs), fmax, _CMP_GT_OQ);
      fs = _mm512_mask_mov_pd(fs, slip, _mm512_or_pd(_mm512_andnot_pd(sign, fmax), _mm512_and_pd(sign, fs)));
      fs = _mm512_maskz_mov_pd(static_cast<__mmask8>(on), fs);
      store_state(pfs, pm, C.kp0, C.pcompact, cold[c].kp, fs);
      store_state(pfn, pm, C.kp0, C.pcompact, cold[c].kp, fn);
      fnt = fn;
      fst = fs;
    }
    // parallel_bond(): dFn = -kbar_n*A*vn*dt, dFs = -kbar_s*A*vs*dt, dM = -kbar_n*I*dw*dt
    unsigned keep = 0;
    if (lb) {
      const __m512d vn = f.vn, dw = f.dw;
      const __m512d fn0 = load_state(bfn, bm, C.kb0, C.bcompact, cold[c].kb);
      const __m512d fs0 = load_state(bfs, bm, C.kb0, C.bcompact, cold[c].kb);
      const __m512d m0 = load_state(bmom, bm, C.kb0, C.bcompact, cold[c].kb);
      const __m512d fn = _mm512_fnmadd_pd(_mm512_mul_pd(_mm512_load_pd(C.knA), vn), h, fn0);
      const __m512d fs = _mm512_fnmadd_pd(_mm512_mul_pd(_mm512_load_pd(C.ksA), vs), h, fs0);
      const __m512d mo = _mm512_fnmadd_pd(_mm512_mul_pd(_mm512_load_pd(C.knI), dw), h, m0);
      // sigma_max = -Fn/A + |M|*Rbar/I >= sigma_c -> tensile, else tau_max = |Fs|/A >= tau_c -> shear.
      // Lanes within the chunk's limits cannot break; the exact check runs only where one is reached.
      __mmask8 safe = _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(lb), _mm512_abs_pd(mo),
                                              _mm512_set1_pd(C.mom_lim), _CMP_LE_OQ);
      safe = _mm512_mask_cmp_pd_mask(safe, fn, _mm512_set1_pd(C.fn_lim), _CMP_GE_OQ);
      safe = _mm512_mask_cmp_pd_mask(safe, _mm512_abs_pd(fs), _mm512_set1_pd(C.fs_lim), _CMP_LE_OQ);
      const unsigned cand = lb & ~static_cast<unsigned>(safe);
      unsigned ten = 0, brk = 0;
      if (__builtin_expect(cand != 0, 0)) {
        const LinkCold& K = cold[c];
        const __m512d ia = _mm512_load_pd(K.ia);
        const __m512d sig = _mm512_fmsub_pd(_mm512_abs_pd(mo), _mm512_load_pd(K.roi), _mm512_mul_pd(fn, ia));
        const __m512d tau = _mm512_mul_pd(_mm512_abs_pd(fs), ia);
        ten = _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(lb), sig, _mm512_load_pd(K.sc), _CMP_GE_OQ);
        brk = ten | _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(lb), tau, _mm512_load_pd(K.tc), _CMP_GE_OQ);
      }
      keep = lb & ~brk;
      const __mmask8 kk = static_cast<__mmask8>(keep);
      store_state(bfn, bm, C.kb0, C.bcompact, cold[c].kb, _mm512_mask_mov_pd(fn0, kk, fn));
      store_state(bfs, bm, C.kb0, C.bcompact, cold[c].kb, _mm512_mask_mov_pd(fs0, kk, fs));
      store_state(bmom, bm, C.kb0, C.bcompact, cold[c].kb, _mm512_mask_mov_pd(m0, kk, mo));
      if (__builtin_expect(brk != 0, 0)) {
        // a broken bond carries nothing from this step on; the linear contact remains
        for (int l = 0; l < 8; ++l) {
          if (!((brk >> l) & 1u)) continue;
          const std::int32_t k =
              C.bcompact ? C.kb0 + __builtin_popcount(bm & ((1u << l) - 1)) : cold[c].kb[l];
          record_break(k, ((ten >> l) & 1u) ? CrackMode::tensile : CrackMode::shear, events);
        }
      }
      fnt = _mm512_mask_add_pd(fnt, kk, fnt, fn);
      fst = _mm512_mask_add_pd(fst, kk, fst, fs);
      mom = _mm512_maskz_mov_pd(kk, mo);
    }
    const unsigned act = on | keep;
    if (!act) return;
    // force on j: F = Fn*n + Fs*t; torques -R'_i*Fs - M on i, -R'_j*Fs + M on j
    // (idle lanes add exact zeros: no branch per lane)
    const __mmask8 ka = static_cast<__mmask8>(act);
    const __m512d fx = _mm512_maskz_fmsub_pd(ka, fnt, nx, _mm512_mul_pd(fst, ny));
    const __m512d fy = _mm512_maskz_fmadd_pd(ka, fnt, ny, _mm512_mul_pd(fst, nx));
    const __m512d ma = _mm512_maskz_fmadd_pd(ka, ri, fst, mom);   // F_i.mz -= R'_i*Fs + M
    const __m512d mb = _mm512_maskz_fnmadd_pd(ka, rj, fst, mom);  // F_j.mz += M - R'_j*Fs
    lane_records(fx, fy, ma, mb, rec);
    scatter_add(F, C.a8, C.b8, rec, 0xFFu);
  };
  if (c0 >= c1) return;
  Front cur{}, nxt{};
  front(c0, cur);
  for (std::size_t c = c0; c < c1; ++c) {
    if (c + 1 < c1) front(c + 1, nxt);
    back(c, cur);
    cur = nxt;
  }
}
#else
void Simulation::links_simd(int, std::size_t, std::size_t, std::vector<CrackEvent>&) {}
#endif

// Items that cross blocks, after all blocks: contacts and bonds; then the crack events of the cycle
// (bond order, stamped with the axial stress of the last cycle's walls) and the wall sums.
void Simulation::stage_boundary() {
#pragma omp single
  {
    auto& ev = block_events_.back();
    ev.clear();
#ifdef PCC_SIMD_AVX512
    links_simd(nblk_, 0, link_chunks_[nblk_].size(), ev);
#else
    contacts_kernel(pair_boundary_);
    bonds_kernel(bond_boundary_, ev);
#endif
    // crack events in bond order, stamped with the step's context
    const std::size_t first = cracks.size();
    const double sax = axial_stress();
    for (auto& be : block_events_)
      for (auto& e : be) {
        e.step = step_count;
        e.time = time;
        e.axial_strain = context_axial_strain;
        e.axial_stress = sax;
        e.cause = context_cause;
        cracks.push_back(e);
      }
    if (cracks.size() - first > 1)
      std::sort(cracks.begin() + first, cracks.end(),
                [](const CrackEvent& p, const CrackEvent& q) { return p.bond < q.bond; });
#ifndef PCC_SIMD_AVX512
    for (int w = 0; w < 4; ++w)  // 4. ball-wall contacts (the SIMD build does them tile by tile)
      if (walls[w].active) walls_range(w, 0, static_cast<std::int32_t>(walls[w].cand.size()), wall_part_[0][w]);
#endif
    for (int w = 0; w < 4; ++w) {
      Wall& wl = walls[w];
      wl.force = wall_part_[0][w].force;
      wl.shear_force = wall_part_[0][w].shear;
      wl.stiffness = wall_part_[0][w].stiffness;
      wl.contacts = wall_part_[0][w].contacts;
      for (int b = 1; b < nblk_; ++b) {
        wl.force += wall_part_[b][w].force;
        wl.shear_force += wall_part_[b][w].shear;
        wl.stiffness += wall_part_[b][w].stiffness;
        wl.contacts += wall_part_[b][w].contacts;
      }
    }
  }
}

void Simulation::record_break(std::int32_t k, CrackMode mode, std::vector<CrackEvent>& events) {
  const Hot& A = hot_[slot_[bonds.i[k]]];
  const Hot& B = hot_[slot_[bonds.j[k]]];
  const double dx = B.x - A.x, dy = B.y - A.y;
  const double d = std::sqrt(dx * dx + dy * dy);
  const double nx = dx / d, ny = dy / d;
  const double ri = A.r - 0.5 * (A.r + B.r - d);
  CrackEvent e;
  e.x = A.x + ri * nx;  // contact point
  e.y = A.y + ri * ny;
  double ang = std::atan2(ny, nx) + 0.5 * kPi;  // the crack line is normal to the bond axis
  ang = std::fmod(ang, kPi);
  if (ang < 0) ang += kPi;
  e.orientation = ang;
  e.size = 2.0 * bonds.rbar[k];
  e.mode = mode;
  e.bond = k;
  events.push_back(e);
  bonds.intact[k] = 0;
  bonds.mode[k] = static_cast<std::int32_t>(mode);
  bonds.fn[k] = 0; bonds.fs[k] = 0; bonds.mom[k] = 0;
}

// Ball-wall contacts of the candidates [c0, c1) of wall w (linear contact; the wall's normal points
// into the sample, tangent t = (-ny, nx)); sums into s.
void Simulation::walls_range(int w, std::int32_t c0, std::int32_t c1, WallSum& s) {
  Wall& wl = walls[w];
  const double t = params.thickness, h = dt;
  const double kw = wall_kn(t, params.wall_modulus), ksw = kw / params.stiffness_ratio, mu = params.wall_friction;
  const double nx = wl.axis == 0 ? wl.normal : 0.0, ny = wl.axis == 1 ? wl.normal : 0.0;
  const double tx = -ny, ty = nx;
  const double wvx = wl.axis == 0 ? wl.vel : 0.0, wvy = wl.axis == 1 ? wl.vel : 0.0;
  for (std::int32_t c = c0; c < c1; ++c) {
    const int k = wl.cand[c];
    const Hot& P = hot_[slot_[k]];
    Acc& A = acc_[slot_[k]];
    const double coord = wl.axis == 0 ? P.x : P.y;
    const double dist = wl.normal * (coord - wl.pos);
    const double R = P.r;
    const double overlap = R - dist;
    double fnw, fsw = wl.cand_fs[c];
    // the ball's contact point sits at -R' n from its centre: its tangential velocity is v.t - w*R'
    const double Rc = R - 0.5 * overlap;
    const double vs = (P.vx - wvx) * tx + (P.vy - wvy) * ty - P.w * Rc;
    if (!linear_contact(overlap, vs, h, kw, ksw, mu, fnw, fsw)) {
      wl.cand_fs[c] = 0;
      continue;
    }
    wl.cand_fs[c] = fsw;
    A.fx += fnw * nx + fsw * tx;
    A.fy += fnw * ny + fsw * ty;
    A.mz -= Rc * fsw;
    s.force += fnw;
    s.shear += fsw;
    s.stiffness += kw;
    ++s.contacts;
  }
}

// Leapfrog (central difference) with Cundall local damping for particles [p0, p1); reads and zeroes
// their resultants; keeps the maxima of the rebuild and blow-up checks in r.
void Simulation::integrate_range(std::int64_t p0, std::int64_t p1, Red& red) {
  // runs of consecutive record slots (a range lies in the ring or among the waiting particles)
  while (p0 < p1) {
    const std::int64_t s = slot_[p0];
    const std::int64_t len = s < nblk_ * ring_ ? std::min(p1 - p0, ring_ - (s & (ring_ - 1))) : p1 - p0;
    integrate_run(p0, p0 + len, acc_.data() + s, red);
    p0 += len;
  }
}

void Simulation::integrate_run(std::int64_t p0, std::int64_t p1, Acc* __restrict Fr, Red& red) {
  const double h = dt, alpha = params.damping;
  double* __restrict x = particles.x.data();
  double* __restrict y = particles.y.data();
  double* __restrict vx = particles.vx.data();
  double* __restrict vy = particles.vy.data();
  double* __restrict w = particles.w.data();
  double* __restrict th = particles.theta.data();
  const double* __restrict r = particles.r.data();
  const double* __restrict im = inv_m_.data();
  const double* __restrict iI = inv_I_.data();
  double* __restrict fx = particles.fx.data();
  double* __restrict fy = particles.fy.data();
  double* __restrict mz = particles.mz.data();
  Acc* __restrict F = Fr;  // F[p - p0]: particle p's record
  const double* __restrict x0 = search_.x0().data();
  const double* __restrict y0 = search_.y0().data();
  const double* __restrict r0 = search_.r0().data();
  double md2 = red.md2, mdr = red.mdr, mv2 = red.mv2, mw = red.mw;
  double probe = red.probe;  // sum of v - v: 0 while every new velocity is finite, NaN otherwise
#pragma omp simd reduction(max : md2, mdr, mv2, mw) reduction(+ : probe)
  for (std::int64_t p = p0; p < p1; ++p) {
    // leapfrog (central difference): v(t+dt/2) = v(t-dt/2) + F(t)/m*dt, Cundall local damping on F
    const double Fx = F[p - p0].fx, Fy = F[p - p0].fy, Mz = F[p - p0].mz;
    F[p - p0].fx = 0; F[p - p0].fy = 0; F[p - p0].mz = 0; F[p - p0].pad = 0;  // zero for the next cycle
    fx[p] = Fx; fy[p] = Fy; mz[p] = Mz;  // resultants stay visible in the public arrays
    const double nvx = vx[p] + local_damping(Fx, vx[p], alpha) * im[p] * h;
    const double nvy = vy[p] + local_damping(Fy, vy[p], alpha) * im[p] * h;
    const double nw = w[p] + local_damping(Mz, w[p], alpha) * iI[p] * h;
    vx[p] = nvx; vy[p] = nvy; w[p] = nw;
    x[p] += nvx * h; y[p] += nvy * h; th[p] += nw * h;
    const double dx = x[p] - x0[p], dy = y[p] - y0[p];
    md2 = std::max(md2, dx * dx + dy * dy);
    mdr = std::max(mdr, r[p] - r0[p]);
    mv2 = std::max(mv2, nvx * nvx + nvy * nvy);
    mw = std::max(mw, std::fabs(nw));
    probe += (nvx - nvx) + (nvy - nvy) + (nw - nw);
  }
  red.md2 = md2; red.mdr = mdr; red.mv2 = mv2; red.mw = mw; red.probe = probe;
}

// The particles not integrated during the block pass (all of them in scalar builds), then the checks.
void Simulation::stage_integrate() {
  const int nblk = nblk_;
#pragma omp for schedule(static)
  for (int b = 0; b < nblk; ++b) {
    const std::int64_t p0 = block_start_[b], p1 = block_start_[b + 1];
#ifdef PCC_SIMD_AVX512
    const std::int64_t e0 = std::min(std::max(early_[2 * b], p0), p1), e1 = std::min(std::max(early_[2 * b + 1], e0), p1);
#else
    const std::int64_t e0 = p0, e1 = p0;
#endif
    if (e0 > p0) integrate_range(p0, e0, red_[b]);
    if (p1 > e1) integrate_range(e1, p1, red_[b]);
  }
#pragma omp single nowait
  {
    // NaN does not survive max(): the probe catches non-finite velocities
    double a = 0, bb = 0, c = 0, v = 0;
    for (int q = 0; q < nblk; ++q) {
      const Red& r = red_[q];
      a = std::max(a, r.md2);
      bb = std::max(bb, r.mdr);
      v = std::max(v, r.mv2);
      if (!(r.mv2 < 1e300) || !(r.mw < 1e300) || !(r.probe == 0.0)) c = 1;
    }
    max_disp2_ = c > 0 ? 1e300 : a;
    max_v2_ = c > 0 ? 1e300 : v;
    const double half = 0.5 * search_.skin();
    if (std::sqrt(a) + bb + wall_moved_ > half) need_rebuild_ = true;
    stage_move_walls();  // 6. wall motion (velocities set by the protocol's servo)
  }
}

void Simulation::stage_move_walls() {
  for (int k = 0; k < 4; ++k) {
    Wall& wl = walls[k];
    wl.pos += wl.vel * dt;
    wall_moved_ = std::max(wall_moved_, std::fabs(wl.pos - wall_pos0_[k]));
  }
}

void Simulation::check_blowup() {
  const bool bad = !(max_v2_ < 1e299);
  const bool periodic = step_count % config.simulation.check_interval == 0;
  if (!bad && !periodic) return;
  // a particle that moves more than Rmin/2 in one step is never quasi-static: the run has gone unstable
  const double step_move = std::sqrt(max_v2_) * dt;
  if (bad || step_move > 0.5 * config.sample.rmin) {
    std::ostringstream os;
    os << "numerical blow-up at step " << step_count << " (t = " << time << " s): ";
    if (bad) os << "non-finite particle velocity";
    else os << "a particle moved " << step_move << " m in one step (> Rmin/2 = " << 0.5 * config.sample.rmin << " m)";
    os << "; time step " << dt << " s";
    if (config.simulation.timestep > 0) os << " was forced by simulation.timestep";
    os << ". Reduce simulation.timestep or simulation.timestep_safety.";
    throw NumericalError(os.str());
  }
}

// ---------------------------------------------------------------- measurement
double Simulation::axial_stress() const {
  const double w = width(), t = params.thickness;
  return 0.5 * (walls[kBottom].force + walls[kTop].force) / (w * t);
}
double Simulation::lateral_stress() const {
  const double h = height(), t = params.thickness;
  return 0.5 * (walls[kLeft].force + walls[kRight].force) / (h * t);
}

Measurement Simulation::measure() const {
  Measurement m;
  m.width = width();
  m.height = height();
  m.axial_stress = axial_stress();
  m.lateral_stress = lateral_stress();
  m.kinetic_energy = kinetic_energy();
  return m;
}

double Simulation::kinetic_energy() const {
  double e = 0;
  for (std::size_t k = 0; k < particles.size(); ++k)
    e += 0.5 * particles.m[k] * (particles.vx[k] * particles.vx[k] + particles.vy[k] * particles.vy[k]) +
         0.5 * particles.I[k] * particles.w[k] * particles.w[k];
  return e;
}

double Simulation::bond_strain_energy() const {
  double e = 0;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (!bonds.intact[k]) continue;
    const double knA = bonds.kn[k] * bonds.area[k], ksA = bonds.ks[k] * bonds.area[k];
    const double knI = bonds.kn[k] * bonds.inertia[k];
    e += 0.5 * bonds.fn[k] * bonds.fn[k] / knA + 0.5 * bonds.fs[k] * bonds.fs[k] / ksA +
         0.5 * bonds.mom[k] * bonds.mom[k] / knI;
  }
  return e;
}

double Simulation::contact_strain_energy() const {
  double e = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (pairs.fn[k] <= 0) continue;
    e += 0.5 * pairs.fn[k] * pairs.fn[k] / pairs.kn[k] + 0.5 * pairs.fs[k] * pairs.fs[k] / pairs.ks[k];
  }
  const double kw = wall_kn(params.thickness, params.wall_modulus), ksw = kw / params.stiffness_ratio;
  for (const auto& wl : walls) {
    if (!wl.active) continue;
    for (std::size_t c = 0; c < wl.cand.size(); ++c) {
      const int k = wl.cand[c];
      const double coord = wl.axis == 0 ? particles.x[k] : particles.y[k];
      const double ov = particles.r[k] - wl.normal * (coord - wl.pos);
      if (ov <= 0) continue;
      e += 0.5 * kw * ov * ov + 0.5 * wl.cand_fs[c] * wl.cand_fs[c] / ksw;
    }
  }
  return e;
}

std::vector<int> Simulation::contact_counts(bool with_walls, double max_gap) const {
  std::vector<int> c(particles.size(), 0);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs.i[k], b = pairs.j[k];
    const double dx = particles.x[b] - particles.x[a], dy = particles.y[b] - particles.y[a];
    const double rs = particles.r[a] + particles.r[b] + max_gap;
    if (max_gap > 0 ? dx * dx + dy * dy <= rs * rs : dx * dx + dy * dy < rs * rs) { ++c[a]; ++c[b]; }
  }
  if (with_walls)
    for (const auto& wl : walls) {
      if (!wl.active) continue;
      for (auto k : wl.cand) {
        const double coord = wl.axis == 0 ? particles.x[k] : particles.y[k];
        if (wl.normal * (coord - wl.pos) < particles.r[k] + max_gap) ++c[k];
      }
    }
  return c;
}

std::size_t Simulation::count_cracks(CrackMode m) const {
  std::size_t c = 0;
  for (const auto& e : cracks) c += e.mode == m;
  return c;
}

double Simulation::porosity() const {
  double a = 0;
  for (double R : particles.r) a += kPi * R * R;
  return 1.0 - a / (width() * height());
}

void Simulation::servo_walls(double axial_stress, double lateral_stress, double vmax) {
  const double t = params.thickness;
  walls[kBottom].vel = servo_velocity(kBottom, axial_stress * width() * t, vmax);
  walls[kTop].vel = servo_velocity(kTop, axial_stress * width() * t, vmax);
  walls[kLeft].vel = servo_velocity(kLeft, lateral_stress * height() * t, vmax);
  walls[kRight].vel = servo_velocity(kRight, lateral_stress * height() * t, vmax);
}

double Simulation::servo_velocity(int w, double target_force, double vmax_in) const {
  const Wall& wl = walls[w];
  const double K = wl.stiffness > 0 ? wl.stiffness : wall_kn(params.thickness, params.wall_modulus);
  const double G = config.test.servo_gain / (K * dt);
  // positive error (too little force) moves the wall into the sample, along its normal
  double v = wl.normal * G * (target_force - wl.force);
  // default limit (confinement, corrosion, relaxation): test.servo_max_velocity, 0.5 m/s when automatic
  // (the loading's lateral servo passes its own, rate-proportional limit: BiaxialTest::lateral_vmax)
  const double vmax = vmax_in > 0 ? vmax_in : (config.test.servo_max_velocity > 0 ? config.test.servo_max_velocity : 0.5);
  return std::max(-vmax, std::min(vmax, v));
}

}  // namespace pcc
