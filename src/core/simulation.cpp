// pcc_lab core: the DEM cycle. See simulation.hpp for the pipeline.
#include "pcc_lab/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "pcc_lab/contact_law.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcc {

namespace {
constexpr double kPi = 3.14159265358979323846;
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
  block_events_.assign(threads_ + 1, {});
  red_.assign(4 * threads_, 0.0);
  need_rebuild_ = true;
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
  // particle blocks: contiguous index ranges (spatial strips after sort_spatially), one per thread
  const std::int64_t n = static_cast<std::int64_t>(particles.size());
  block_start_.assign(threads_ + 1, 0);
  for (int b = 0; b <= threads_; ++b) block_start_[b] = n * b / threads_;
  partition_items(pairs.i, pairs.j, block_start_, pair_blocks_, pair_boundary_);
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
  // bonds: block split and the per-bond constants of the hot loop (kbar_n*A, kbar_s*A, kbar_n*I, 1/A, Rbar/I)
  partition_items(bonds.i, bonds.j, block_start_, bond_blocks_, bond_boundary_);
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
  hot_.resize(particles.size());
  acc_.resize(particles.size());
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

// ---------------------------------------------------------------- the cycle
void Simulation::step() {
  if (bond_adj_dirty_ || !search_.valid(particles.size()) ||
      block_start_.size() != static_cast<std::size_t>(threads_ + 1) ||
      block_start_.back() != static_cast<std::int64_t>(particles.size()))
    need_rebuild_ = true;
#pragma omp parallel num_threads(threads_)
  {
    stage_neighbors();   // 1. neighbour search (Verlet list rebuild when a particle moved skin/2)
    stage_pack();        //    packed particle state for the force loops, resultants zeroed
    stage_contacts();    // 2. linear contacts -> particle resultants
    stage_bonds();       // 3. parallel bonds -> particle resultants, crack events
    stage_walls();       // 4. ball-wall contacts -> resultants, wall forces
    stage_integrate();   // 5. leapfrog integration with local damping
    stage_move_walls();  // 6. wall motion (velocities set by the protocol's servo)
  }
  ++step_count;
  time += dt;
  check_blowup();
  if (on_step) on_step(*this);
}

void Simulation::stage_neighbors() {
#pragma omp single
  {
    if (need_rebuild_) rebuild_lists();
  }
}

// Contacts and bonds: each thread owns one block of particles and the items (pairs, bonds) whose both
// ends lie in it; it computes their forces and adds them to its particles' resultants directly. Items
// that cross blocks follow serially. The hot loops read a packed copy of the particle state (one cache
// line per particle) made at the start of the cycle, and accumulate into packed resultants.

void Simulation::stage_pack() {
  const int nblk = threads_;
#pragma omp for schedule(static, 1)
  for (int blk = 0; blk < nblk; ++blk) {
    const double* __restrict x = particles.x.data();
    const double* __restrict y = particles.y.data();
    const double* __restrict vx = particles.vx.data();
    const double* __restrict vy = particles.vy.data();
    const double* __restrict w = particles.w.data();
    const double* __restrict r = particles.r.data();
    Hot* __restrict h = hot_.data();
    Acc* __restrict f = acc_.data();
    for (std::int64_t p = block_start_[blk]; p < block_start_[blk + 1]; ++p) {
      h[p].x = x[p]; h[p].y = y[p]; h[p].vx = vx[p]; h[p].vy = vy[p]; h[p].w = w[p]; h[p].r = r[p];
      f[p].fx = 0; f[p].fy = 0; f[p].mz = 0;
    }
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

void Simulation::stage_contacts() {
  const int nblk = static_cast<int>(pair_blocks_.size());
#pragma omp for schedule(static, 1)
  for (int blk = 0; blk < nblk; ++blk) contacts_kernel(pair_blocks_[blk]);
#pragma omp single
  contacts_kernel(pair_boundary_);
}

void Simulation::stage_bonds() {
  const int nblk = static_cast<int>(bond_blocks_.size());
#pragma omp for schedule(static, 1)
  for (int blk = 0; blk < nblk; ++blk) {
    block_events_[blk].clear();
    bonds_kernel(bond_blocks_[blk], block_events_[blk]);
  }
#pragma omp single
  {
    auto& ev = block_events_.back();
    ev.clear();
    bonds_kernel(bond_boundary_, ev);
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
  }
}

void Simulation::record_break(std::int32_t k, CrackMode mode, std::vector<CrackEvent>& events) {
  const Hot& A = hot_[bonds.i[k]];
  const Hot& B = hot_[bonds.j[k]];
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

void Simulation::stage_walls() {
#pragma omp single
  {
    const double t = params.thickness, h = dt;
    const double kw = wall_kn(t, params.wall_modulus), ksw = kw / params.stiffness_ratio, mu = params.wall_friction;
    for (auto& wl : walls) {
      wl.force = 0; wl.shear_force = 0; wl.stiffness = 0; wl.contacts = 0;
      if (!wl.active) continue;
      // normal from the wall into the sample, tangent t = (-ny, nx)
      const double nx = wl.axis == 0 ? wl.normal : 0.0, ny = wl.axis == 1 ? wl.normal : 0.0;
      const double tx = -ny, ty = nx;
      const double wvx = wl.axis == 0 ? wl.vel : 0.0, wvy = wl.axis == 1 ? wl.vel : 0.0;
      for (std::size_t c = 0; c < wl.cand.size(); ++c) {
        const int k = wl.cand[c];
        const double coord = wl.axis == 0 ? particles.x[k] : particles.y[k];
        const double dist = wl.normal * (coord - wl.pos);
        const double R = particles.r[k];
        const double overlap = R - dist;
        double fnw, fsw = wl.cand_fs[c];
        // the ball's contact point sits at -R' n from its centre: its tangential velocity is v.t - w*R'
        const double Rc = R - 0.5 * overlap;
        const double vs = (particles.vx[k] - wvx) * tx + (particles.vy[k] - wvy) * ty - particles.w[k] * Rc;
        if (!linear_contact(overlap, vs, h, kw, ksw, mu, fnw, fsw)) {
          wl.cand_fs[c] = 0;
          continue;
        }
        wl.cand_fs[c] = fsw;
        acc_[k].fx += fnw * nx + fsw * tx;
        acc_[k].fy += fnw * ny + fsw * ty;
        acc_[k].mz -= Rc * fsw;
        wl.force += fnw;
        wl.shear_force += fsw;
        wl.stiffness += kw;
        ++wl.contacts;
      }
    }
  }
}

void Simulation::stage_integrate() {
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
  const Acc* __restrict F = acc_.data();
  const double* __restrict x0 = search_.x0().data();
  const double* __restrict y0 = search_.y0().data();
  const double* __restrict r0 = search_.r0().data();
  const int nblk = threads_;
#pragma omp for schedule(static, 1)
  for (int b = 0; b < nblk; ++b) {
    double md2 = 0, mdr = 0, mv2 = 0, mw = 0;
    const std::int64_t p0 = block_start_[b], p1 = block_start_[b + 1];
#pragma omp simd reduction(max : md2, mdr, mv2, mw)
    for (std::int64_t p = p0; p < p1; ++p) {
      // leapfrog (central difference): v(t+dt/2) = v(t-dt/2) + F(t)/m*dt, Cundall local damping on F
      const double Fx = F[p].fx, Fy = F[p].fy, Mz = F[p].mz;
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
    }
    // NaN does not survive max(): check the block's velocities explicitly when the maxima look odd
    double bad = 0;
    if (!(mv2 < 1e300) || !(mw < 1e300)) bad = 1;
    else
      for (std::int64_t p = p0; p < p1; ++p)
        if (std::isnan(vx[p]) || std::isnan(vy[p]) || std::isnan(w[p])) { bad = 1; break; }
    red_[4 * b] = md2;
    red_[4 * b + 1] = mdr;
    red_[4 * b + 2] = bad;
    red_[4 * b + 3] = mv2;
  }
#pragma omp single
  {
    double a = 0, bb = 0, c = 0, v = 0;
    for (int q = 0; q < nblk; ++q) {
      a = std::max(a, red_[4 * q]);
      bb = std::max(bb, red_[4 * q + 1]);
      c = std::max(c, red_[4 * q + 2]);
      v = std::max(v, red_[4 * q + 3]);
    }
    max_disp2_ = c > 0 ? 1e300 : a;
    max_v2_ = c > 0 ? 1e300 : v;
    const double half = 0.5 * search_.skin();
    if (std::sqrt(a) + bb + wall_moved_ > half) need_rebuild_ = true;
  }
}

void Simulation::stage_move_walls() {
#pragma omp single
  {
    for (int k = 0; k < 4; ++k) {
      Wall& wl = walls[k];
      wl.pos += wl.vel * dt;
      wall_moved_ = std::max(wall_moved_, std::fabs(wl.pos - wall_pos0_[k]));
    }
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

double Simulation::servo_velocity(int w, double target_force, double vmax_in) const {
  const Wall& wl = walls[w];
  const double K = wl.stiffness > 0 ? wl.stiffness : wall_kn(params.thickness, params.wall_modulus);
  const double G = config.test.servo_gain / (K * dt);
  // positive error (too little force) moves the wall into the sample, along its normal
  double v = wl.normal * G * (target_force - wl.force);
  const double vmax = vmax_in > 0 ? vmax_in : config.test.servo_max_velocity;
  return std::max(-vmax, std::min(vmax, v));
}

}  // namespace pcc
