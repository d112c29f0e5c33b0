// pcc_lab core: material genesis.
#include "pcc_lab/genesis.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pcc_lab/contact_law.hpp"
#include "pcc_lab/rng.hpp"

namespace pcc {
namespace {
constexpr double kPi = 3.14159265358979323846;

/// Random sequential addition of disks (radius r*factor) into [0,W]x[0,H] without overlap.
void place_random(Simulation& sim, const std::vector<double>& radii, double factor, Rng& rng) {
  const auto& cfg = sim.config;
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

std::size_t install_bonds(Simulation& sim, double max_gap, std::uint64_t rng_seed) {
  const auto& mat = sim.config.material;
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

GenesisReport run_genesis(Simulation& sim, const ProgressFn& progress) {
  const Config& cfg = sim.config;
  const auto& g = cfg.genesis;
  GenesisReport rep;
  const double W = cfg.sample.width, H = cfg.sample.height;
  const double a = cfg.sample.rmin, b = cfg.sample.rmin * cfg.sample.radius_ratio;
  // count from the target porosity: N*pi*E[R^2] = (1 - n)*W*H, E[R^2] = (a^2 + ab + b^2)/3 (uniform R)
  const double mean_area = kPi * (a * a + a * b + b * b) / 3.0;
  const std::size_t n = static_cast<std::size_t>(std::llround((1.0 - g.target_porosity) * W * H / mean_area));
  Rng geo(mix_seed(cfg.seed, 0));
  std::vector<double> radii(n);
  for (auto& R : radii) R = geo.uniform(a, b);

  sim.particles = Particles{};
  sim.bonds = Bonds{};
  sim.cracks.clear();
  sim.pairs = PairList{};
  sim.walls[kBottom].pos = 0; sim.walls[kTop].pos = H; sim.walls[kLeft].pos = 0; sim.walls[kRight].pos = W;
  for (auto& w : sim.walls) { w.vel = 0; w.active = true; w.cand.clear(); w.cand_fs.clear(); }
  place_random(sim, radii, g.initial_radius_factor, geo);
  rep.placed = n;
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
  // 3b. isotropic stress installation (P&C 2004): all radii are scaled together until the wall stress
  // is the target. A uniform radius change moves every overlap at once, so the stress answers within a
  // cycle (sigma ~ E* x radius strain in a dense 2D packing): the servo closes 30 % of the error a cycle.
  const double target = g.isotropic_stress, Estar = cfg.material.contact_modulus;
  double sigma = 0, scale = 1.0;
  auto install_stress = [&](int max_steps) {
    int held = 0;
    for (int k = 0; k < max_steps; ++k) {
      const double sa = sim.axial_stress(), sl = sim.lateral_stress();
      sigma = 0.5 * (sa + sl);
      const double tol = g.stress_tolerance * target;
      held = (std::fabs(sa - target) < tol && std::fabs(sl - target) < tol) ? held + 1 : 0;
      if (held >= 200 && max_steps > 1000) break;
      const double rel = std::max(-1e-4, std::min(1e-4, 0.3 * (target - sigma) / Estar));
      scale *= 1.0 + rel;
      for (std::size_t q = 0; q < rfull.size(); ++q) sim.particles.r[q] = scale * rfull[q];
      sim.step();
      ++steps;
      if (progress && k % 500 == 0) {
        std::ostringstream os;
        os << "isotropic stress " << sigma / 1e6 << " MPa -> " << target / 1e6 << " MPa";
        progress("genesis", 0.3 + 0.4 * std::min(1.0, double(k) / max_steps), os.str());
      }
    }
  };
  install_stress(g.max_steps);
  // 4. floaters: particles with fewer than min_contacts neighbours (walls included) within the bond
  // gap. As in PFC's BPM genesis they are grown, a little at a time while the assembly cycles, until
  // they are seated (capped at 1.5x their drawn radius); any that still float are then removed, and the
  // removal repeats until none is left. The radius servo holds the isotropic stress meanwhile.
  const double gap = g.bond_gap * cfg.sample.rmin;
  std::vector<double> rdrawn = rfull;
  for (int round = 0; round < 150; ++round) {
    sim.update_lists();
    auto cnt = sim.contact_counts(true, gap);
    std::size_t grown = 0;
    for (std::size_t q = 0; q < cnt.size(); ++q)
      if (cnt[q] < g.min_contacts && rfull[q] < 1.5 * rdrawn[q]) {
        rfull[q] *= 1.02;
        ++grown;
      }
    if (!grown) break;
    install_stress(50);
  }
  for (int round = 0; round < 50; ++round) {
    sim.update_lists();
    auto cnt = sim.contact_counts(true, gap);
    std::vector<char> keep(cnt.size(), 1);
    std::size_t removed = 0;
    for (std::size_t q = 0; q < cnt.size(); ++q)
      if (cnt[q] < g.min_contacts) { keep[q] = 0; ++removed; }
    if (!removed) break;
    rep.floaters_removed += removed;
    sim.remove_particles(keep);
    std::vector<double> rf;
    for (std::size_t q = 0; q < keep.size(); ++q)
      if (keep[q]) rf.push_back(rfull[q]);
    rfull.swap(rf);
  }
  rep.isotropic_stress = sigma;
  sim.set_masses_from_radii();
  // 5. bonds on every contact
  rep.bonds = install_bonds(sim, gap, mix_seed(cfg.seed, 1));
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
  // genesis breaks (if any) are not test cracks
  sim.cracks.clear();
  rep.particles = sim.particles.size();
  rep.porosity = sim.porosity();
  {
    sim.update_lists();
    auto cnt = sim.contact_counts(false);
    double s = 0;
    for (int c : cnt) s += c;
    rep.coordination = rep.particles ? s / rep.particles : 0;
  }
  rep.steps = steps;
  if (progress) progress("genesis", 1.0, "sample ready");
  return rep;
}

}  // namespace pcc
