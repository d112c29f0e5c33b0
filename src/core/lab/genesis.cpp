// pcc_lab core: material genesis.
#include "pcc_lab/lab/genesis.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pcc_lab/engine/contact_law.hpp"
#include "pcc_lab/base/rng.hpp"

namespace pcc {
namespace {
constexpr double kPi = 3.14159265358979323846;

/// Random sequential addition of disks (radius r*factor) into [0,W]x[0,H] without overlap.
void place_random(Simulation& sim, const Config& cfg, const std::vector<double>& radii, double factor, Rng& rng) {
  const double W = cfg.sample.width, H = cfg.sample.height;
  double rmax = 0;
  for (double R : radii) rmax = std::max(rmax, R * factor);
  const double cell = 2 * rmax;
  const int nx = std::max(1, static_cast<int>(W / cell)), ny = std::max(1, static_cast<int>(H / cell));
  const double cw = W / nx, ch = H / ny;
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(nx) * ny);
  std::vector<double> px, py, pr;
  for (std::size_t k = 0; k < radii.size(); ++k) {
    const double R = radii[k] * factor;
    bool ok = false;
    for (int attempt = 0; attempt < 2000 && !ok; ++attempt) {
      const double x = rng.uniform(R, W - R), y = rng.uniform(R, H - R);
      const int cx = std::min(nx - 1, static_cast<int>(x / cw)), cy = std::min(ny - 1, static_cast<int>(y / ch));
      ok = true;
      for (int yy = std::max(0, cy - 1); yy <= std::min(ny - 1, cy + 1) && ok; ++yy)
        for (int xx = std::max(0, cx - 1); xx <= std::min(nx - 1, cx + 1) && ok; ++xx)
          for (int q : grid[static_cast<std::size_t>(yy) * nx + xx]) {
            const double dx = px[q] - x, dy = py[q] - y, rs = pr[q] + R;
            if (dx * dx + dy * dy < rs * rs) { ok = false; break; }
          }
      if (ok) {
        grid[static_cast<std::size_t>(cy) * nx + cx].push_back(static_cast<int>(px.size()));
        px.push_back(x); py.push_back(y); pr.push_back(R);
      }
    }
    if (!ok) {
      std::ostringstream os;
      os << "genesis: could not place particle " << k << " of " << radii.size()
         << " without overlap; lower genesis.initial_radius_factor or genesis.target_porosity";
      throw InputError(os.str());
    }
  }
  const double rho = cfg.sample.density, t = cfg.sample.thickness;
  for (std::size_t k = 0; k < radii.size(); ++k) {
    const double m = rho * kPi * radii[k] * radii[k] * t;  // mass of the full-size disk throughout
    sim.particles.add(px[k], py[k], pr[k], m, 0.5 * m * radii[k] * radii[k], static_cast<std::int64_t>(k));
  }
}
}  // namespace

std::uint64_t mix_seed(std::int64_t seed, std::uint64_t stream) {
  // splitmix64 finaliser
  std::uint64_t z = static_cast<std::uint64_t>(seed) + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::size_t install_bonds(Simulation& sim, const MaterialConfig& mat, double max_gap, std::uint64_t rng_seed) {
  const double t = sim.params.thickness;
  Rng rng(rng_seed);
  sim.update_lists();
  std::size_t added = 0;
  const auto& P = sim.particles;
  for (std::size_t k = 0; k < sim.pairs.size(); ++k) {
    const int a = sim.pairs.i[k], b = sim.pairs.j[k];
    const double dx = P.x[b] - P.x[a], dy = P.y[b] - P.y[a];
    const double gap = std::sqrt(dx * dx + dy * dy) - P.r[a] - P.r[b];
    if (gap > max_gap) continue;
    // Rbar = lambda*min(Ri,Rj); kbar_n = Ebar/(Ri+Rj) [Pa/m]; kbar_s = kbar_n/kappabar (P&C 2004)
    const double rbar = mat.bond_radius_multiplier * std::min(P.r[a], P.r[b]);
    const double kn = mat.bond_modulus / (P.r[a] + P.r[b]);
    const double ks = kn / mat.bond_stiffness_ratio;
    const double sc = rng.positive_normal(mat.bond_normal_strength_mean, mat.bond_normal_strength_std);
    const double tc = rng.positive_normal(mat.bond_shear_strength_mean, mat.bond_shear_strength_std);
    sim.bonds.add(a, b, rbar, kn, ks, sc, tc, t);
    ++added;
  }
  sim.invalidate();
  return added;
}

GenesisReport run_genesis(Simulation& sim, const Config& cfg, const ProgressFn& progress) {
  const auto& g = cfg.genesis;
  GenesisReport rep;
  const double W = cfg.sample.width, H = cfg.sample.height;
  const double a = cfg.sample.rmin, b = cfg.sample.rmin * cfg.sample.radius_ratio;
  // count from the target porosity: N*pi*E[R^2] = (1 - n)*W*H, E[R^2] = (a^2 + ab + b^2)/3 (uniform R)
  const std::size_t n = estimated_particles(cfg);
  Rng geo(mix_seed(cfg.seed, 0));
  std::vector<double> radii(n);
  for (auto& R : radii) R = geo.uniform(a, b);

  sim.keep_spatial_order = false;  // the order is fixed while genesis holds per-particle radii (rfull)
  sim.particles = Particles{};
  sim.bonds = Bonds{};
  sim.cracks.clear();
  sim.pairs = PairList{};
  sim.walls[kBottom].pos = 0; sim.walls[kTop].pos = H; sim.walls[kLeft].pos = 0; sim.walls[kRight].pos = W;
  for (auto& w : sim.walls) { w.vel = 0; w.active = true; w.cand.clear(); w.cand_fs.clear(); }
  place_random(sim, cfg, radii, g.initial_radius_factor, geo);
  rep.placed = static_cast<std::int64_t>(n);
  sim.sort_spatially();
  std::vector<double> rfull(sim.particles.size());
  // radii after sorting: recover full radii from the mass (m = rho*pi*R^2*t)
  for (std::size_t k = 0; k < rfull.size(); ++k)
    rfull[k] = std::sqrt(sim.particles.m[k] / (cfg.sample.density * kPi * cfg.sample.thickness));

  // time step: estimated at full size (denser neighbour lists give a conservative step)
  const std::vector<double> rstart = sim.particles.r;
  sim.particles.r = rfull;
  sim.invalidate();
  sim.update_timestep();
  sim.particles.r = rstart;
  sim.invalidate();

  const double saved_mu = sim.params.friction;
  sim.params.friction = g.friction;
  const double f0 = g.initial_radius_factor;
  std::int64_t steps = 0;
  // 3a. expansion
  for (int k = 1; k <= g.expansion_steps; ++k) {
    const double s = f0 + (1.0 - f0) * k / g.expansion_steps;
    for (std::size_t q = 0; q < rfull.size(); ++q) sim.particles.r[q] = s * rfull[q];
    sim.step();
    ++steps;
    if (progress && k % 500 == 0) progress("genesis", 0.3 * k / g.expansion_steps, "expanding radii");
  }
  // 3b. isotropic stress installation (P&C 2004): all radii are scaled together (one factor `scale`, so
  // the radius ratio never changes) until the wall stress is the target. A uniform radius change moves
  // every overlap at once, so the stress answers within a cycle (sigma ~ E* x radius strain in a dense 2D
  // packing): the servo closes 30 % of the error a cycle, at most 1e-4 of the radius.
  // Converged: the 200-cycle means of both wall stresses (axial, lateral) within stress_tolerance of the
  // target. Returns whether it converged within max_steps.
  const double target = g.isotropic_stress, Estar = cfg.material.contact_modulus;
  const double tol = g.stress_tolerance * target;
  double scale = 1.0;
  auto apply_radii = [&] {
    for (std::size_t q = 0; q < rfull.size(); ++q) sim.particles.r[q] = scale * rfull[q];
  };
  double block_error = 1.0;  // error of the last 200-cycle block mean (reported as isotropic_stress_error)
  auto install_stress = [&](int max_steps, double stage0, double stage1) {
    double suma = 0, suml = 0;
    int inblock = 0;
    for (int k = 0; k < max_steps; ++k) {
      const double sa = sim.axial_stress(), sl = sim.lateral_stress();
      const double sigma = 0.5 * (sa + sl);
      // converged: the 200-cycle means of both wall stresses within the tolerance (a block mean, not every
      // cycle: a small sample's wall stress fluctuates by ~10 % from cycle to cycle)
      suma += sa;
      suml += sl;
      if (++inblock == 200) {
        const double ea = std::fabs(suma / inblock - target), el = std::fabs(suml / inblock - target);
        block_error = std::max(ea, el) / target;
        suma = suml = 0;
        inblock = 0;
        if (ea < tol && el < tol) {
          for (auto& w : sim.walls) w.vel = 0;
          return true;
        }
      }
      const double rel = std::max(-1e-4, std::min(1e-4, 0.3 * (target - sigma) / Estar));
      scale *= 1.0 + rel;
      apply_radii();
      // the walls servo each direction to the target too (limited to genesis.wall_velocity): a fixed box
      // leaves a random packing anisotropic (axial and lateral stress differ by a factor up to 4 after
      // the expansion) and only slow rearrangement evens it out; the box changes by ~1e-4.
      sim.servo_walls(target, target, g.wall_velocity);
      sim.step();
      ++steps;
      if (progress && k % 500 == 0) {
        std::ostringstream os;
        os << "isotropic stress " << sa / 1e6 << " / " << sl / 1e6 << " MPa -> " << target / 1e6 << " MPa";
        progress("genesis", stage0 + (stage1 - stage0) * std::min(1.0, double(k) / max_steps), os.str());
      }
    }
    for (auto& w : sim.walls) w.vel = 0;
    return false;
  };
  install_stress(g.max_steps, 0.3, 0.5);
  // 4. floaters: particles with fewer than min_contacts neighbours (walls included) within the bond gap.
  // As in PFC's BPM genesis (P&C 2004 Sec. 3.1 step 4) they are grown, 2 % at a time, with the assembly
  // cycled between rounds so that they seat; a floater never grows past the largest drawn radius
  // ratio*Rmin (so every radius stays in scale*[Rmin, ratio*Rmin]). The global radius servo is paused
  // while floaters grow (growing them with a servo running shrinks the rest of the assembly to make room:
  // the two feed each other); it re-installs the stress afterwards. Floaters that still float are removed.
  const double gap = g.bond_gap * cfg.sample.rmin;
  auto floaters = [&] {
    sim.update_lists();
    auto cnt = sim.contact_counts(true, gap);
    std::vector<std::size_t> f;
    for (std::size_t q = 0; q < cnt.size(); ++q)
      if (cnt[q] < g.min_contacts) f.push_back(q);
    return f;
  };
  auto grow_floaters = [&](int pass) {
    for (int round = 0; round < 100; ++round) {
      std::size_t grown = 0;
      for (std::size_t q : floaters())
        if (rfull[q] < b) {
          rfull[q] = std::min(b, rfull[q] * 1.02);
          ++grown;
        }
      if (!grown) break;
      apply_radii();
      for (int k = 0; k < 50; ++k, ++steps) sim.step();
      if (progress && round % 10 == 0)
        progress("genesis", 0.5 + 0.02 * pass, "pass " + std::to_string(pass + 1) + ": growing " + std::to_string(grown) + " floaters");
    }
  };
  // Each pass: grow the floaters (capped), remove those still floating (one round only: removing a disk can
  // unseat its neighbours, and removing those at once cascades through a frictionless packing), then
  // re-install the isotropic stress, which re-seats the neighbours; repeat until no floater is left.
  auto remove = [&](const std::vector<std::size_t>& f) {
    std::vector<char> keep(rfull.size(), 1);
    for (std::size_t q : f) keep[q] = 0;
    rep.floaters_removed += static_cast<std::int64_t>(f.size());
    sim.remove_particles(keep);
    std::vector<double> rf;
    for (std::size_t q = 0; q < keep.size(); ++q)
      if (keep[q]) rf.push_back(rfull[q]);
    rfull.swap(rf);
  };
  rep.converged = false;
  for (int pass = 0; pass < 5; ++pass) {
    grow_floaters(pass);
    auto f = floaters();
    if (f.empty() && pass > 0) break;
    if (!f.empty()) remove(f);
    rep.converged = install_stress(g.max_steps, 0.6, 0.7);
    if (!rep.converged) break;
    if (floaters().empty()) break;
  }
  // A jammed frictionless packing re-forms a few rattlers whenever its stress is re-installed: the last ones
  // (load-free by definition) are removed without re-installing, until none is left.
  for (int round = 0; round < 50 && rep.converged; ++round) {
    auto f = floaters();
    if (f.empty()) break;
    remove(f);
  }
  rep.isotropic_stress = 0.5 * (sim.axial_stress() + sim.lateral_stress());
  rep.isotropic_stress_error = block_error;
  rep.radius_scale = scale;
  sim.set_masses_from_radii();
  // 5. bonds on every contact
  rep.bonds = static_cast<std::int64_t>(install_bonds(sim, cfg.material, gap, mix_seed(cfg.seed, 1)));
  if (progress) progress("genesis", 0.75, "bonds installed");
  // 6. relax with the material friction under a small wall stress
  sim.params.friction = saved_mu;
  sim.update_timestep();
  for (int k = 0; k < g.relax_steps; ++k) {
    sim.servo_walls(g.relax_stress, g.relax_stress);
    sim.step();
    ++steps;
  }
  for (auto& w : sim.walls) w.vel = 0;
  // genesis breaks (if any) are not test cracks; count them (a sound sample has none)
  rep.genesis_cracks = static_cast<std::int64_t>(sim.cracks.size());
  sim.cracks.clear();
  rep.particles = static_cast<std::int64_t>(sim.particles.size());
  rep.porosity = sim.porosity();
  {
    sim.update_lists();
    auto cnt = sim.contact_counts(false);
    double s = 0;
    for (int c : cnt) s += c;
    rep.coordination = rep.particles ? s / rep.particles : 0;
  }
  if (!sim.particles.r.empty()) {
    rep.radius_min = *std::min_element(sim.particles.r.begin(), sim.particles.r.end());
    rep.radius_max = *std::max_element(sim.particles.r.begin(), sim.particles.r.end());
  }
  rep.locked_in_bond_stress_ratio = max_bond_stress_ratio(sim);
  rep.steps = steps;
  rep.known = true;
  sim.genesis = rep.quality();
  // the promises every sample keeps (the full tolerances: check_genesis_quality, docs/model.md)
  if (!rep.converged) {
    std::ostringstream os;
    os << "genesis: the isotropic stress did not converge within genesis.max_steps = " << g.max_steps
       << " (" << rep.isotropic_stress_error << " relative error; genesis.stress_tolerance = "
       << g.stress_tolerance << ")";
    throw GenesisError(os.str());
  }
  if (rep.particles < 50 || rep.floaters_removed > 0.05 * rep.placed) {
    std::ostringstream os;
    os << "genesis: " << rep.floaters_removed << " of " << rep.placed << " particles were floaters ("
       << rep.particles << " left); the packing is not a bonded sample (check sample.radius_ratio, "
       << "genesis.min_contacts, genesis.bond_gap)";
    throw GenesisError(os.str());
  }
  if (progress) progress("genesis", 1.0, "sample ready");
  return rep;
}

void check_genesis_quality(const GenesisReport& rep, const Config& cfg, const GenesisTolerances& tol) {
  std::ostringstream os;
  const double ratio = rep.radius_min > 0 ? rep.radius_max / rep.radius_min : 0;
  const double bpp = rep.particles ? 2.0 * rep.bonds / rep.particles : 0;
  if (!rep.converged) os << "isotropic stress not converged";
  else if (ratio > cfg.sample.radius_ratio * (1 + tol.radius_ratio_slack))
    os << "radius ratio " << ratio << " > sample.radius_ratio " << cfg.sample.radius_ratio;
  else if (rep.radius_scale < tol.radius_scale_min || rep.radius_scale > tol.radius_scale_max)
    os << "radius scale " << rep.radius_scale << " outside [" << tol.radius_scale_min << ", " << tol.radius_scale_max << "]";
  else if (rep.porosity < tol.porosity_min || rep.porosity > tol.porosity_max)
    os << "porosity " << rep.porosity << " outside [" << tol.porosity_min << ", " << tol.porosity_max << "]";
  else if (bpp < tol.bonds_per_particle_min || bpp > tol.bonds_per_particle_max)
    os << "bonds per particle " << bpp << " outside [" << tol.bonds_per_particle_min << ", " << tol.bonds_per_particle_max << "]";
  else if (rep.floaters_removed > tol.max_floater_fraction * rep.placed)
    os << rep.floaters_removed << " floaters removed of " << rep.placed;
  if (!os.str().empty()) throw GenesisError("genesis quality: " + os.str());
}

double max_bond_stress_ratio(const Simulation& sim) {
  const auto& B = sim.bonds;
  double m = 0;
  for (std::size_t k = 0; k < B.size(); ++k) {
    if (!B.intact[k]) continue;
    double sigma, tau;
    bond_stresses(B.fn[k], B.fs[k], B.mom[k], B.area[k], B.inertia[k], B.rbar[k], sigma, tau);
    m = std::max(m, std::max(sigma / B.sigma_c[k], tau / B.tau_c[k]));
  }
  return m;
}

}  // namespace pcc
