// pcc_lab core: the DEM cycle. See simulation.hpp for the pipeline.
#include "pcc_lab/engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "engine_lists.hpp"  // private to the engine (src/core)
#include "pcc_lab/engine/contact_law.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcc {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kTile = 256;  // particles per tile of the block pass
}  // namespace

// ---------------------------------------------------------------- the private loop structures
namespace detail {
EngineListsPtr::EngineListsPtr() : p_(new EngineLists) {}
EngineListsPtr::~EngineListsPtr() { delete p_; }
EngineListsPtr::EngineListsPtr(const EngineListsPtr& o) : p_(new EngineLists(*o.p_)) {}
EngineListsPtr& EngineListsPtr::operator=(const EngineListsPtr& o) {
  if (this != &o) *p_ = *o.p_;
  return *this;
}
}  // namespace detail

EngineParams engine_params(const Config& cfg) {
  EngineParams p;
  p.thickness = cfg.sample.thickness;
  p.contact_modulus = cfg.material.contact_modulus;
  p.stiffness_ratio = cfg.material.stiffness_ratio;
  p.friction = cfg.material.friction;
  p.wall_modulus = cfg.material.wall_modulus;
  p.wall_friction = cfg.material.wall_friction;
  p.damping = cfg.simulation.damping;
  p.simulation = cfg.simulation;
  p.density = cfg.sample.density;
  p.rmin = cfg.sample.rmin;
  p.width = cfg.sample.width;
  p.height = cfg.sample.height;
  p.servo_gain = cfg.test.servo_gain;
  p.servo_max_velocity = cfg.test.servo_max_velocity;
  return p;
}

Simulation::Simulation(const EngineParams& p) : params(p), backend_(&detail::select_backend(p.simulation.backend)) {
  // walls: bottom (y = 0, normal +y), top (y = H, -y), left (x = 0, +x), right (x = W, -x)
  walls[kBottom].axis = 1; walls[kBottom].normal = +1; walls[kBottom].pos = 0;
  walls[kTop].axis = 1;    walls[kTop].normal = -1;    walls[kTop].pos = p.height;
  walls[kLeft].axis = 0;   walls[kLeft].normal = +1;   walls[kLeft].pos = 0;
  walls[kRight].axis = 0;  walls[kRight].normal = -1;  walls[kRight].pos = p.width;
  set_threads(p.simulation.threads);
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

std::string Simulation::backend() const { return backend_->name; }

void Simulation::set_backend(const std::string& name) {
  backend_ = &detail::select_backend(name);
  params.simulation.backend = name;
}

void Simulation::set_masses_from_radii() {
  const double rho = params.density, t = params.thickness;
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

namespace {
double largest_radius(const Particles& p) {
  double rmax = 0;
  for (double R : p.r) rmax = std::max(rmax, R);
  return rmax;
}

template <class T>
void permute(std::vector<T>& v, const std::vector<int>& perm) {
  if (v.size() != perm.size()) return;  // an array not in use (e.g. resultants before the first cycle)
  std::vector<T> q(v.size());
  for (std::size_t k = 0; k < perm.size(); ++k) q[k] = v[perm[k]];
  v.swap(q);
}

template <class T>
void gather(std::vector<T>& v, const std::vector<std::size_t>& order) {
  std::vector<T> q(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) q[k] = v[order[k]];
  v.swap(q);
}

/// The bonds gathered (new bond k is old bond from[k]) and the crack log, which names bonds by index,
/// renamed with them; a crack whose bond is gone names bond -1.
void gather_bonds(Bonds& bonds, std::vector<CrackEvent>& cracks, const std::vector<std::size_t>& from) {
  const std::size_t nold = bonds.size();
  bonds.for_each_array([&](auto& v) { gather(v, from); });
  std::vector<std::int64_t> renamed(nold, -1);
  for (std::size_t k = 0; k < from.size(); ++k) renamed[from[k]] = static_cast<std::int64_t>(k);
  for (auto& c : cracks) c.bond = c.bond >= 0 && static_cast<std::size_t>(c.bond) < nold ? renamed[c.bond] : -1;
}
}  // namespace

void Simulation::remove_particles(const std::vector<char>& keep) {
  auto map = particles.compact(keep);
  std::vector<std::size_t> kept;  // the bonds whose two ends stay, in order
  const std::size_t nbnd = bonds.size();
  for (std::size_t k = 0; k < nbnd; ++k)
    if (map[bonds.i[k]] >= 0 && map[bonds.j[k]] >= 0) kept.push_back(k);
  gather_bonds(bonds, cracks, kept);  // a crack of a bond that went with its particles names bond -1
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    bonds.i[k] = map[bonds.i[k]];
    bonds.j[k] = map[bonds.j[k]];
  }
  // pair indices are stale: drop history (only used during setup)
  pairs = PairList{};
  for (auto& w : walls) { w.cand.clear(); w.cand_fs.clear(); }
  invalidate();
}


void Simulation::permute_particles(const std::vector<int>& perm) {
  const std::size_t n = particles.size();
  std::vector<int> inv(n);
  for (std::size_t k = 0; k < n; ++k) inv[perm[k]] = static_cast<int>(k);
  particles.for_each_array([&](auto& v) { permute(v, perm); });
  // bonds keep their index here (the callers put them in order again: order_bonds); their ends are
  // renumbered with i < j kept. Swapping the ends flips the normal n and the tangent t = perp(n) together, so Fn and Fs
  // (components along n and t) are unchanged, while the moment, carried as the one on end i, changes sign.
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    int a = inv[bonds.i[k]], b = inv[bonds.j[k]];
    if (a > b) { std::swap(a, b); bonds.mom[k] = -bonds.mom[k]; }
    bonds.i[k] = a; bonds.j[k] = b;
  }
  // listed pairs keep their contact history (Fs, Fn as for bonds), renumbered, i < j, sorted by (i, j)
  // as the neighbour search's history merge reads them
  const std::size_t np = pairs.size();
  for (std::size_t k = 0; k < np; ++k) {
    int a = inv[pairs.i[k]], b = inv[pairs.j[k]];
    if (a > b) std::swap(a, b);
    pairs.i[k] = a; pairs.j[k] = b;
  }
  std::vector<std::size_t> order(np);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return pairs.i[a] != pairs.i[b] ? pairs.i[a] < pairs.i[b] : pairs.j[a] < pairs.j[b];
  });
  gather(pairs.i, order); gather(pairs.j, order);
  if (pairs.fs.size() == np) gather(pairs.fs, order);
  if (pairs.fn.size() == np) gather(pairs.fn, order);
  if (pairs.kn.size() == np) gather(pairs.kn, order);
  if (pairs.ks.size() == np) gather(pairs.ks, order);
  // wall candidates, ascending, with their shear history
  for (auto& w : walls) {
    std::vector<std::size_t> co(w.cand.size());
    for (auto& c : w.cand) c = inv[c];
    std::iota(co.begin(), co.end(), 0);
    std::sort(co.begin(), co.end(), [&](std::size_t a, std::size_t b) { return w.cand[a] < w.cand[b]; });
    gather(w.cand, co);
    if (w.cand_fs.size() == co.size()) gather(w.cand_fs, co);
  }
  ++spatial_sorts_;
  invalidate();
}

namespace {
template <class T>
std::size_t heap(const std::vector<T>& v) { return v.capacity() * sizeof(T); }
template <class T>
std::size_t heap(const std::vector<std::vector<T>>& v) {
  std::size_t s = v.capacity() * sizeof(std::vector<T>);
  for (const auto& e : v) s += heap(e);
  return s;
}
}  // namespace

std::vector<std::pair<std::string, std::size_t>> Simulation::memory_breakdown() const {
  std::size_t part = heap(inv_m_) + heap(inv_I_), bnd = 0;
  particles.for_each_array([&](const auto& v) { part += heap(v); });
  bonds.for_each_array([&](const auto& v) { bnd += heap(v); });
  const std::size_t prs = heap(pairs.i) + heap(pairs.j) + heap(pairs.fs) + heap(pairs.fn) + heap(pairs.kn) + heap(pairs.ks);
  std::size_t wl = 0;
  for (const auto& w : walls) wl += heap(w.cand) + heap(w.cand_fs);
  const std::size_t items = heap(pair_blocks_) + heap(bond_blocks_) + heap(pair_boundary_) + heap(bond_boundary_) +
                            heap(block_start_) + heap(L_->tiles) + heap(L_->early) + heap(L_->broken);
  return {{"particles", part},
          {"bonds", bnd},
          {"pairs", prs},
          {"wall_candidates", wl},
          {"cracks", heap(cracks) + heap(block_events_)},
          {"neighbour_search", search_.memory_bytes()},
          {"packed_state", heap(L_->hot) + heap(L_->acc) + heap(L_->slot)},
          {"link_chunks", heap(L_->chunks)},
          {"link_cold", heap(L_->cold)},
          {"item_lists", items}};
}

void Simulation::sort_spatially() {
  const std::size_t n = particles.size();
  if (n == 0) return;
  const std::vector<int> perm = spatial_order(particles, 2 * largest_radius(particles), spatial_curve);
  permute_particles(perm);
  order_bonds();
  if (on_reorder) on_reorder(perm);
}

void Simulation::order_bonds() {
  const std::size_t nbnd = bonds.size();
  std::vector<std::size_t> order(nbnd);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return bonds.i[a] != bonds.i[b] ? bonds.i[a] < bonds.i[b] : bonds.j[a] < bonds.j[b];
  });
  gather_bonds(bonds, cracks, order);
  for (BondHolder* h : bond_holders) h->bonds_reordered(order);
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
    const double k = contact_kn(params.rmin, params.rmin, params.thickness, params.contact_modulus);
    const double m = params.density * kPi * params.rmin * params.rmin * params.thickness;
    dtc = std::sqrt(m / (2 * k));
  }
  return params.simulation.timestep_safety * dtc;
}

void Simulation::update_timestep() {
  if (params.simulation.density_scaling) {
    // every particle gets the mass that makes its own critical step equal to dt/safety
    if (need_rebuild_ || !search_.valid(particles.size())) rebuild_lists();
    const double target = params.simulation.timestep > 0 ? params.simulation.timestep
                                                         : critical_timestep() * params.simulation.density_scaling_factor;
    const double s = target / params.simulation.timestep_safety;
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
  dt = params.simulation.timestep > 0 ? params.simulation.timestep : critical_timestep();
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
  const double skin = params.simulation.skin * params.rmin;
  // keep the curve order (cache locality) once particles have moved out of it; the test reads the state
  // only (positions, radii, ids, order), so every run through the same state (any thread count, any
  // backend, resumed from a checkpoint) re-sorts at the same cycle
  if (keep_spatial_order && particles.size() > 1) {
    const double cell = 2 * largest_radius(particles);
    if (spatial_disorder(particles, cell, spatial_curve) > kSpatialDisorderLimit) {
      const std::vector<int> perm = spatial_order(particles, cell, spatial_curve);
      permute_particles(perm);
      order_bonds();  // the link chunks then read and write the bond state contiguously
      if (on_reorder) on_reorder(perm);
    }
  }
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
  nblk_ = block_count(n, params.simulation.blocks);
  block_start_.assign(nblk_ + 1, 0);
  for (int b = 0; b <= nblk_; ++b) block_start_[b] = n * b / nblk_;
  block_events_.assign(nblk_ + 1, {});
  L_->broken.assign(nblk_ + 1, {});
  red_.assign(nblk_, Red{});
  wall_part_.assign(nblk_, {});
  partition_items(pairs.i, pairs.j, block_start_, pair_blocks_, pair_boundary_);
  // bonds: block split and the per-bond constants of the hot loop (kbar_n*A, kbar_s*A, kbar_n*I)
  partition_items(bonds.i, bonds.j, block_start_, bond_blocks_, bond_boundary_);
  build_chunks();  // also sizes the packed records (resultants zeroed) and their slots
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
  st.spatial_sorts = spatial_sorts_;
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
  spatial_sorts_ = st.spatial_sorts;
}

// ---------------------------------------------------------------- the cycle
void Simulation::step() {
  for (Fix* f : fixes) f->pre_cycle(*this);  // 0. the processes: what this cycle integrates
  if (bond_adj_dirty_ || !search_.valid(particles.size()) ||
      block_start_.size() != static_cast<std::size_t>(block_count(particles.size(), params.simulation.blocks) + 1) ||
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
  for (Fix* f : fixes) f->end_of_cycle(*this);  // 7. the processes: measure, record, decide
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
    const std::int64_t e0 = L_->early[2 * blk], e1 = L_->early[2 * blk + 1];
    std::int64_t packed = block_start_[blk];
    for (const detail::Tile& t : L_->tiles[blk]) {
      if (t.pack_hi > packed) {
        pack_range(packed, t.pack_hi);
        packed = t.pack_hi;
      }
      links(blk, t.c0, t.c1, block_events_[blk]);  // 2. contacts and 3. bonds
      for (int w = 0; w < 4; ++w)                   // 4. ball-wall contacts
        if (t.w1[w] > t.w0[w] && walls[w].active) walls_range(w, t.w0[w], t.w1[w], ws[w]);
      const std::int64_t i0 = std::max(t.p0, e0), i1 = std::min(t.p1, e1);
      if (i1 > i0) integrate_range(i0, i1, red_[blk]);  // 5. integration of the complete particles
    }
  }
}

void Simulation::pack_range(std::int64_t p0, std::int64_t p1) {
  backend_->pack(particles.x.data(), particles.y.data(), particles.vx.data(), particles.vy.data(),
                 particles.w.data(), particles.r.data(), L_->hot.data(), L_->slot.data(), p0, p1);
}

// ---------------------------------------------------------------- the link structures
// Chunks of 8 links (engine_lists.hpp) per block and for the boundary, in order of the first particle;
// tiles; record slots. Every backend walks these same chunks, so every particle sums its forces in the
// same order whatever the backend and the thread count.
namespace {

/// A link: a listed pair (kp >= 0) with the intact bond on it (kb >= 0) if any, or a bond alone (kp < 0).
struct Link {
  std::int32_t i, j, kp, kb;
};

/// The listed pair of each intact bond (i < j): pair_bond[p] is the bond on pair p (-1: none), bond_listed[k]
/// whether bond k has a listed pair. The pairs are grouped by first particle (the list is in (i, j) order;
/// any other order is sorted here first).
void pair_bonds(const PairList& pairs, const Bonds& bonds, std::size_t npart, std::vector<std::int32_t>& pair_bond,
                std::vector<char>& bond_listed) {
  const std::size_t np = pairs.size(), nbd = bonds.size();
  std::vector<std::int32_t> porder(np);
  std::iota(porder.begin(), porder.end(), 0);
  auto pless = [&](std::int32_t p, std::int32_t q) {
    return pairs.i[p] != pairs.i[q] ? pairs.i[p] < pairs.i[q] : pairs.j[p] < pairs.j[q];
  };
  if (!std::is_sorted(porder.begin(), porder.end(), pless)) std::stable_sort(porder.begin(), porder.end(), pless);
  std::vector<std::int32_t> pstart(npart + 1, 0);
  for (std::size_t q = 0; q < np; ++q) ++pstart[pairs.i[porder[q]] + 1];
  for (std::size_t p = 0; p < npart; ++p) pstart[p + 1] += pstart[p];
  pair_bond.assign(np, -1);
  bond_listed.assign(nbd, 0);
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
}

/// The chunk of the links [l0, l0 + n), n <= 8: their ends, stiffnesses, bond constants, lane masks, and the
/// breakage limits of the fast path.
void emit_chunk(const std::vector<Link>& links, std::size_t l0, int n, const PairList& pairs, const Bonds& bonds,
                std::vector<detail::LinkChunk>& H, std::vector<detail::LinkCold>& Cc) {
  H.emplace_back();
  Cc.emplace_back();
  detail::LinkChunk& ch = H.back();
  detail::LinkCold& cc = Cc.back();
  ch = detail::LinkChunk{};
  cc = detail::LinkCold{};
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
      const std::int32_t k = L.kb;  // the values the kernels fetch for the exact check (LinkArgs)
      ia_max = std::max(ia_max, 1.0 / bonds.area[k]);
      roi_max = std::max(roi_max, bonds.rbar[k] / bonds.inertia[k]);
      sc_min = std::min(sc_min, bonds.sigma_c[k]);
      tc_min = std::min(tc_min, bonds.tau_c[k]);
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
}

/// The particles of each block that no boundary link touches: the longest run of them is integrated during
/// the block pass (early[2 blk], early[2 blk + 1]); the rest wait for the boundary items.
void mark_early_runs(detail::EngineLists& L, const std::vector<std::int64_t>& block_start, int nblk, std::size_t npart) {
  std::vector<char> late(npart, 0);
  for (const detail::LinkChunk& ch : L.chunks[nblk])
    for (std::uint32_t q = 0; q < ch.n; ++q) {
      late[ch.a8[q] / 8] = 1;
      late[ch.b8[q] / 8] = 1;
    }
  L.early.assign(2 * nblk, 0);
  for (int blk = 0; blk < nblk; ++blk) {
    const std::int64_t P0 = block_start[blk], P1 = block_start[blk + 1];
    std::int64_t best0 = P0, best1 = P0;
    for (std::int64_t p = P0; p < P1;) {
      if (late[p]) { ++p; continue; }
      std::int64_t q = p;
      while (q < P1 && !late[q]) ++q;
      if (q - p > best1 - best0) { best0 = p; best1 = q; }
      p = q;
    }
    L.early[2 * blk] = best0;
    L.early[2 * blk + 1] = best1;
  }
}

/// Record slots: a ring for the tiles in flight (a tile's links reach from its first particle up to its
/// pack_hi), then the particles integrated after the boundary items; the chunks' ends point at the slots.
void assign_record_slots(detail::EngineLists& L, const std::vector<std::int64_t>& block_start, int nblk, std::size_t npart) {
  std::int64_t win = 8;
  for (const auto& tb : L.tiles)
    for (const detail::Tile& t : tb) win = std::max(win, t.pack_hi - t.p0);
  L.ring = 8;
  while (L.ring < win) L.ring *= 2;
  L.slot.resize(npart);
  const std::int64_t nring = nblk * L.ring;  // one ring per block
  std::uint32_t nlate = 0;
  for (int blk = 0; blk < nblk; ++blk)
    for (std::int64_t p = block_start[blk]; p < block_start[blk + 1]; ++p) {
      const bool early = p >= L.early[2 * blk] && p < L.early[2 * blk + 1];
      L.slot[p] = early ? static_cast<std::uint32_t>(blk * L.ring + (p & (L.ring - 1))) : static_cast<std::uint32_t>(nring) + nlate++;
    }
  for (auto& H : L.chunks)
    for (detail::LinkChunk& ch : H)
      for (int l = 0; l < 8; ++l) {
        ch.a8[l] = L.slot[ch.a8[l] / 8] * 8u;
        ch.b8[l] = L.slot[ch.b8[l] / 8] * 8u;
      }
  L.hot.assign(static_cast<std::size_t>(nring) + nlate, detail::Hot{0, 0, 0, 0, 0, 0, 0, 0});
  L.acc.assign(static_cast<std::size_t>(nring) + nlate, detail::Acc{0, 0, 0, 0});  // the cycle keeps it zero
}

}  // namespace

void Simulation::build_chunks() {
  const int nblk = nblk_ + 1;  // blocks, then the boundary
  L_->chunks.assign(nblk, {});
  L_->cold.assign(nblk, {});
  L_->tiles.assign(nblk_, {});
  std::vector<std::int32_t> pair_bond;
  std::vector<char> bond_listed;
  pair_bonds(pairs, bonds, particles.size(), pair_bond, bond_listed);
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
    auto& H = L_->chunks[blk];
    auto& Cc = L_->cold[blk];
    const std::size_t ntile = blk < nblk_ ? static_cast<std::size_t>((block_start_[blk + 1] - block_start_[blk]) / kTile + 1) : 1;
    H.reserve(links.size() / 8 + ntile + 1);
    Cc.reserve(links.size() / 8 + ntile + 1);
    auto emit_range = [&](std::size_t l0, std::size_t l1) {
      for (std::size_t l = l0; l < l1; l += 8)
        emit_chunk(links, l, static_cast<int>(std::min<std::size_t>(8, l1 - l)), pairs, bonds, H, Cc);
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
      detail::Tile t;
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
      L_->tiles[blk].push_back(t);
    }
  }
  mark_early_runs(*L_, block_start_, nblk_, particles.size());
  assign_record_slots(*L_, block_start_, nblk_, particles.size());
}

// 2. contacts and 3. bonds of chunks [c0, c1) of block blk (nblk_: the boundary) by the backend; then the
// crack events of the bonds that broke, in the order the kernel found them.
void Simulation::links(int blk, std::size_t c0, std::size_t c1, std::vector<CrackEvent>& events) {
  if (c0 >= c1) return;
  detail::LinkArgs a;
  a.chunks = L_->chunks[blk].data();
  a.cold = L_->cold[blk].data();
  a.P = &L_->hot.data()->x;
  a.F = &L_->acc.data()->fx;
  a.pair_fs = pairs.fs.data();
  a.pair_fn = pairs.fn.data();
  a.intact = bonds.intact.data();
  a.bond_fn = bonds.fn.data();
  a.bond_fs = bonds.fs.data();
  a.bond_mom = bonds.mom.data();
  a.bond_area = bonds.area.data();
  a.bond_rbar = bonds.rbar.data();
  a.bond_inertia = bonds.inertia.data();
  a.bond_sc = bonds.sigma_c.data();
  a.bond_tc = bonds.tau_c.data();
  a.bonds = static_cast<std::int64_t>(bonds.size());
  a.dt = dt;
  a.mu = params.friction;
  std::vector<detail::BondBreak>& broken = L_->broken[blk];
  broken.clear();
  backend_->links(a, c0, c1, broken);
  for (const detail::BondBreak& b : broken) record_break(b.bond, b.mode, events);
}

// Items that cross blocks, after all blocks: contacts and bonds; then the crack events of the cycle
// (bond order, stamped with the axial stress of the last cycle's walls) and the wall sums.
void Simulation::stage_boundary() {
#pragma omp single
  {
    auto& ev = block_events_.back();
    ev.clear();
    links(nblk_, 0, L_->chunks[nblk_].size(), ev);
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
  const detail::Hot& A = L_->hot[L_->slot[bonds.i[k]]];
  const detail::Hot& B = L_->hot[L_->slot[bonds.j[k]]];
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
    const detail::Hot& P = L_->hot[L_->slot[k]];
    detail::Acc& A = L_->acc[L_->slot[k]];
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
    const std::int64_t s = L_->slot[p0], ring = L_->ring;
    const std::int64_t len = s < nblk_ * ring ? std::min(p1 - p0, ring - (s & (ring - 1))) : p1 - p0;
    integrate_run(p0, p0 + len, &L_->acc[s].fx, red);
    p0 += len;
  }
}

void Simulation::integrate_run(std::int64_t p0, std::int64_t p1, double* F, Red& red) {
  detail::IntegrateArgs a;
  a.x = particles.x.data(); a.y = particles.y.data(); a.vx = particles.vx.data(); a.vy = particles.vy.data();
  a.w = particles.w.data(); a.theta = particles.theta.data(); a.r = particles.r.data();
  a.inv_m = inv_m_.data(); a.inv_I = inv_I_.data();
  a.fx = particles.fx.data(); a.fy = particles.fy.data(); a.mz = particles.mz.data();
  a.x0 = search_.x0().data(); a.y0 = search_.y0().data(); a.r0 = search_.r0().data();
  a.dt = dt;
  a.damping = params.damping;
  detail::Reduce r{red.md2, red.mdr, red.mv2, red.mw, red.probe};
  backend_->integrate(a, p0, p1, F, r);
  red.md2 = r.md2; red.mdr = r.mdr; red.mv2 = r.mv2; red.mw = r.mw; red.probe = r.probe;
}

// The particles not integrated during the block pass (all of them in scalar builds), then the checks.
void Simulation::stage_integrate() {
  const int nblk = nblk_;
#pragma omp for schedule(static)
  for (int b = 0; b < nblk; ++b) {
    const std::int64_t p0 = block_start_[b], p1 = block_start_[b + 1];
    const std::int64_t e0 = std::min(std::max(L_->early[2 * b], p0), p1);
    const std::int64_t e1 = std::min(std::max(L_->early[2 * b + 1], e0), p1);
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
  const bool periodic = step_count % params.simulation.check_interval == 0;
  if (!bad && !periodic) return;
  // a particle that moves more than Rmin/2 in one step is never quasi-static: the run has gone unstable
  const double step_move = std::sqrt(max_v2_) * dt;
  if (bad || step_move > 0.5 * params.rmin) {
    std::ostringstream os;
    os << "numerical blow-up at step " << step_count << " (t = " << time << " s): ";
    if (bad) os << "non-finite particle velocity";
    else os << "a particle moved " << step_move << " m in one step (> Rmin/2 = " << 0.5 * params.rmin << " m)";
    os << "; time step " << dt << " s";
    if (params.simulation.timestep > 0) os << " was forced by simulation.timestep";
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
  for (std::size_t k = 0; k < particles.size(); ++k) {
    if (!(particles.m[k] < 1e300)) continue;  // a rigid particle (a grip, infinite mass) is a boundary, not the sample
    e += 0.5 * particles.m[k] * (particles.vx[k] * particles.vx[k] + particles.vy[k] * particles.vy[k]) +
         0.5 * particles.I[k] * particles.w[k] * particles.w[k];
  }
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

}  // namespace pcc
