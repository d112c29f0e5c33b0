// pcc_lab core: material genesis.
#include "pcc_lab/lab/genesis.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pcc_lab/engine/contact_law.hpp"
#include "pcc_lab/engine/servo.hpp"
#include "pcc_lab/base/rng.hpp"

namespace pcc {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kFastAreaFraction = 0.86;  ///< the expansion compresses to at most this area fraction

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
    const double trunc = mat.strength_truncation_sigmas;
    const double sc = rng.truncated_normal(mat.bond_normal_strength_mean, mat.bond_normal_strength_std, trunc);
    const double tc = rng.truncated_normal(mat.bond_shear_strength_mean, mat.bond_shear_strength_std, trunc);
    sim.bonds.add(a, b, rbar, kn, ks, sc, tc, t);
    ++added;
  }
  sim.invalidate();
  return added;
}

GenesisRecipe genesis_recipe(const Config& cfg, double dt) {
  const auto& g = cfg.genesis;
  GenesisRecipe r;
  // the sample's larger side in mean particle diameters (radii uniform in [Rmin, ratio*Rmin]): the cycle
  // counts scale with it, as the cycles an elastic wave needs to cross the sample do (in a dense packing a
  // wave crosses about one particle in a few cycles at the critical step, whatever the stiffness)
  const double dmean = cfg.sample.rmin * (1.0 + cfg.sample.radius_ratio);
  r.diameters = std::max(cfg.sample.width, cfg.sample.height) / dmean;
  auto cycles = [&](int fixed, double per_diameter) {
    return fixed > 0 ? fixed : std::max(1, static_cast<int>(std::lround(per_diameter * r.diameters)));
  };
  r.expansion_steps = cycles(g.expansion_steps, g.expansion_cycles_per_diameter);
  r.max_steps = cycles(g.max_steps, g.max_cycles_per_diameter);
  r.relax_steps = g.relax_steps > 0 ? g.relax_steps
                                    : static_cast<int>(std::lround(g.relax_cycles_per_diameter * r.diameters));
  // isotropic stress as an overlap strain sigma0/E* (P&C 2004 install a low isotropic stress, small against
  // the strength, so that the locked-in forces are small): 1.0 MPa for the default limestone
  r.isotropic_stress = g.isotropic_stress > 0 ? g.isotropic_stress : g.isotropic_stress_ratio * cfg.material.contact_modulus;
  r.relax_stress = g.relax_stress > 0 ? g.relax_stress : g.relax_stress_ratio * r.isotropic_stress;
  // wall speed limit [m/s]: wall_speed_ratio target overlaps (sigma0/E* x Rmin) a cycle, so that a wall never
  // outruns the packing's response
  r.wall_velocity = g.wall_velocity > 0 ? g.wall_velocity
                                        : g.wall_speed_ratio * r.isotropic_stress / cfg.material.contact_modulus * cfg.sample.rmin / dt;
  return r;
}

namespace {

/// The genesis procedure's state: the sample, the full (unscaled) radii and the common servo scale.
struct GenesisRun {
  Simulation& sim;
  const Config& cfg;
  const ProgressFn& progress;
  GenesisRecipe recipe;
  GenesisReport rep;
  std::vector<double> rfull;
  double scale = 1.0, block_error = 1.0, coordination_seen = 0;
  std::int64_t steps = 0;

  void apply_radii() {
    for (std::size_t q = 0; q < rfull.size(); ++q) sim.particles.r[q] = scale * rfull[q];
  }

  /// A stage of the genesis as a fix (fix.hpp): `go` decides before each cycle (false: the stage is complete),
  /// `act` sets what the cycle integrates (radii, wall velocities); k counts the stage's cycles.
  struct Stage : Fix {
    std::function<bool(std::int64_t k)> go;
    std::function<void(std::int64_t k)> act;
    std::function<std::string()> what;
    std::int64_t k = 0, planned = 1;
    std::string name() const override { return "genesis"; }
    bool proceed(Simulation&) override { return go(k); }
    void pre_cycle(Simulation&) override {
      if (act) act(k);
    }
    void end_of_cycle(Simulation&) override { ++k; }
    double fraction() const override { return std::min(1.0, double(k) / std::max<std::int64_t>(1, planned)); }
    std::string detail() const override { return what ? what() : std::string(); }
  };
  /// Run a stage to its end; its progress maps onto [f0, f1] of the genesis.
  void run_stage(Stage& st, double f0, double f1) {
    RunControl ctl;
    if (progress)
      ctl.report = [&](const Fix& f, const Simulation&) { progress("genesis", f0 + (f1 - f0) * f.fraction(), f.detail()); };
    steps += run_fix(sim, st, ctl);
  }
  /// n cycles with an optional action before each (the engine's CycleFix).
  void settle(std::int64_t n, std::function<void(Simulation&)> act = {}) {
    CycleFix st("genesis", n, std::move(act));
    steps += run_fix(sim, st);
  }

  /// Steps 1-2: radii, random placement at initial_radius_factor, the time step at full size.
  void place() {
    const double a = cfg.sample.rmin, b = cfg.sample.rmin * cfg.sample.radius_ratio;
    const double W = cfg.sample.width, H = cfg.sample.height;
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
    place_random(sim, cfg, radii, cfg.genesis.initial_radius_factor, geo);
    rep.placed = static_cast<std::int64_t>(n);
    sim.sort_spatially();
    // radii after sorting: recover full radii from the mass (m = rho*pi*R^2*t)
    rfull.resize(sim.particles.size());
    for (std::size_t k = 0; k < rfull.size(); ++k)
      rfull[k] = std::sqrt(sim.particles.m[k] / (cfg.sample.density * kPi * cfg.sample.thickness));
    // time step: estimated at full size (denser neighbour lists give a conservative step)
    const std::vector<double> rstart = sim.particles.r;
    sim.particles.r = rfull;
    sim.invalidate();
    sim.update_timestep();
    sim.particles.r = rstart;
    sim.invalidate();
    recipe = genesis_recipe(cfg, sim.dt);
  }

  /// Step 3a: radii grow (P&C 2004 step 1, the vessel of frictionless walls), linearly over
  /// recipe.expansion_steps to full size, or to an area fraction of kFastAreaFraction = 0.86 if full size is
  /// denser: a target porosity below 0.14 (the soft rock's 0.1: area fraction 0.9) would otherwise start the
  /// decompression from a 10 % radius overlap, and the released energy turns the packing into a granular gas
  /// (all 10 soft-rock seeds failed so). At 0.86 every packing starts from the default limestone's
  /// over-compression (its target, 0.15, is an area fraction of 0.85). If the packing is loose instead (a
  /// high target porosity), the radii keep growing, by half the target overlap strain sigma0/E* a cycle,
  /// until it jams at sigma0 (contact coordination >= 3). Local damping does not cool free flight.
  void expand() {
    const double f0 = cfg.genesis.initial_radius_factor;
    double area = 0;
    for (double R : rfull) area += kPi * R * R;
    const double phi_full = area / (cfg.sample.width * cfg.sample.height);
    const double s1 = std::max(f0, std::min(1.0, std::sqrt(kFastAreaFraction / phi_full)));
    const int n = recipe.expansion_steps;
    Stage grow;  // linear growth to s1 over n cycles
    grow.planned = n;
    grow.go = [n](std::int64_t k) { return k < n; };
    grow.act = [&](std::int64_t k) {
      scale = f0 + (s1 - f0) * double(k + 1) / n;
      apply_radii();
    };
    grow.what = [] { return std::string("expanding radii"); };
    run_stage(grow, 0.0, 0.2);
    const double growth = 0.5 * recipe.isotropic_stress / cfg.material.contact_modulus;
    double z = 0;
    Stage jam;  // a loose packing grows on until it jams at sigma0
    jam.planned = recipe.max_steps;
    jam.go = [&](std::int64_t k) {
      return k < recipe.max_steps &&
             !(internal_mean_stress(&z) >= recipe.isotropic_stress && z >= GenesisTolerances{}.contact_coordination_min);
    };
    jam.act = [&](std::int64_t) {
      scale *= 1.0 + growth;
      apply_radii();
    };
    jam.what = [&] { return "growing to jam: contact coordination " + std::to_string(z); };
    run_stage(jam, 0.2, 0.3);
  }

  /// Step 3b: isotropic stress installation (P&C 2004): all radii are scaled together (one factor `scale`, so
  /// the radius ratio never changes) until the wall stress is the target. A uniform radius change moves every
  /// overlap at once, so the stress answers within a cycle (sigma ~ E* x radius strain in a dense 2D packing):
  /// the servo closes 30 % of the error a cycle, at most 1e-4 of the radius. The walls servo each direction to
  /// the target too (at most recipe.wall_velocity): a fixed box leaves a random packing anisotropic.
  /// Converged: the 200-cycle means of both wall stresses within stress_tolerance of the target (a block mean:
  /// a small sample's wall stress fluctuates by ~10 % from cycle to cycle).
  bool install_stress(double stage0, double stage1) {
    const double target = recipe.isotropic_stress, Estar = cfg.material.contact_modulus;
    const double tol = cfg.genesis.stress_tolerance * target;
    const int max_steps = recipe.max_steps;
    // radius servo on the mean wall stress: each cycle the radii change by the error strain (target - sigma)/E*,
    // at most eta = 1e-3 of the current overlap strain max(sigma, target)/E*, i.e. ~10-30 % of the overlaps per
    // wave transit. Faster decompression (the old clamp: 1e-4 of the radius a cycle, 4x the target overlap
    // strain of the limestone) turns the packing into a granular gas.
    const double eta = 1e-3;
    double suma = 0, suml = 0, sa = 0, sl = 0;
    int inblock = 0;
    bool converged = false;
    Stage servo;
    servo.planned = max_steps;
    servo.go = [&](std::int64_t k) {
      if (k >= max_steps) return false;
      sa = sim.axial_stress();
      sl = sim.lateral_stress();
      suma += sa;
      suml += sl;
      if (++inblock == 200) {
        // the mean within the tolerance, each direction within twice it (a frictional packing keeps a few
        // per cent of anisotropy for long)
        const double ea = std::fabs(suma / inblock - target), el = std::fabs(suml / inblock - target);
        const double em = std::fabs(0.5 * (suma + suml) / inblock - target);
        block_error = std::max(em, 0.5 * std::max(ea, el)) / target;
        suma = suml = 0;
        inblock = 0;
        if (em < tol && ea < 2 * tol && el < 2 * tol && jammed()) return !(converged = true);
      }
      return true;
    };
    servo.act = [&](std::int64_t) {
      const double sm = 0.5 * (sa + sl);
      const double band = eta * std::max(sm, target) / Estar;
      const double rel = std::max(-band, std::min(band, (target - sm) / Estar));
      scale *= 1.0 + rel;
      apply_radii();
      // the walls only even out the anisotropy (each pair servoes to the mean wall stress); the magnitude is the
      // radius servo's: the box stays the nominal one (walls servoing to the target decompress the packing
      // by moving out, 2.4 % of the width on a small sample)
      servo_walls(sim, sm, sm, recipe.wall_velocity);
    };
    servo.what = [&] {
      std::ostringstream os;
      os << "isotropic stress " << sa / 1e6 << " / " << sl / 1e6 << " MPa -> " << target / 1e6 << " MPa";
      return os.str();
    };
    run_stage(servo, stage0, stage1);
    for (auto& w : sim.walls) w.vel = 0;
    return converged;
  }

  /// Mean stress inside the assembly [Pa] (the 2D average stress tensor's trace/2, sigma = (1/V) sum f (x) l
  /// over ball-ball contacts, P&C 2004's measurement-circle stress over the whole box): it answers a uniform
  /// radius change at once, where the wall stress lags by a wave transit.
  double internal_mean_stress(double* coordination = nullptr) const {
    const auto& P = sim.particles;
    const auto& C = sim.pairs;
    double s = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < C.size(); ++k) {
      if (!(C.fn[k] > 0)) continue;
      // branch length Ri + Rj - overlap ~ Ri + Rj: the overlap is ~1e-4 of the radii at these stresses
      s += C.fn[k] * (P.r[C.i[k]] + P.r[C.j[k]]);
      ++n;
    }
    if (coordination) *coordination = P.size() ? 2.0 * n / P.size() : 0.0;
    return s / (2.0 * sim.width() * sim.height() * cfg.sample.thickness);
  }

  /// A jammed packing, not a granular gas whose collisions happen to give the wall stress: the mean contact
  /// coordination (overlapping ball-ball pairs per particle) at least contact_coordination_min.
  bool jammed() {
    sim.update_lists();
    coordination_seen = mean_contacts(sim);
    return coordination_seen >= GenesisTolerances{}.contact_coordination_min;
  }

  /// Floaters: fewer than min_contacts neighbours (walls included) within the bond gap.
  std::vector<std::size_t> floaters() {
    sim.update_lists();
    const auto cnt = sim.contact_counts(true, cfg.genesis.bond_gap * cfg.sample.rmin);
    std::vector<std::size_t> f;
    for (std::size_t q = 0; q < cnt.size(); ++q)
      if (cnt[q] < cfg.genesis.min_contacts) f.push_back(q);
    return f;
  }

  /// As in PFC's BPM genesis (P&C 2004 Sec. 3.1, floater elimination) floaters are grown, 2 % at a time, the
  /// assembly cycled between rounds so that they seat; a floater never grows past ratio*Rmin (every radius
  /// stays in scale*[Rmin, ratio*Rmin]). The radius servo is paused meanwhile (growing floaters with the servo
  /// running shrinks the rest of the assembly to make room: the two feed each other).
  void grow_floaters(int pass) {
    const double b = cfg.sample.rmin * cfg.sample.radius_ratio;
    for (int round = 0; round < 100; ++round) {
      std::size_t grown = 0;
      for (std::size_t q : floaters())
        if (rfull[q] < b) {
          rfull[q] = std::min(b, rfull[q] * 1.02);
          ++grown;
        }
      if (!grown) break;
      apply_radii();
      settle(50);
      if (progress && round % 10 == 0)
        progress("genesis", 0.5 + 0.02 * pass, "pass " + std::to_string(pass + 1) + ": growing " + std::to_string(grown) + " floaters");
    }
  }


  /// Step 4. Each pass grows the floaters (capped at ratio*Rmin) and re-installs the isotropic stress, which
  /// re-seats them and their neighbours, until none is left or 5 passes. A floater is never removed: removing
  /// disks leaves their space empty, and removing the floaters that a removal creates, round after round,
  /// cascades through the packing and carves holes the size of a flaw (issue 25: 102 of 118 removed disks of
  /// seed 1 in two voids of 4 and 1.3 mm; a single removal round a pass still left voids of 2.9 Rmax). The
  /// floaters left after the last pass stay in place as rattlers (rep.rattlers): they bond to the
  /// neighbours they have within the gap, or carry nothing; they fill their pore.
  void eliminate_floaters() {
    rep.converged = false;
    for (int pass = 0; pass < 5; ++pass) {
      grow_floaters(pass);
      rep.converged = install_stress(0.5 + 0.04 * pass, 0.52 + 0.04 * pass);
      if (!rep.converged || floaters().empty()) break;
    }
    if (rep.converged) rep.rattlers = static_cast<std::int64_t>(floaters().size());
  }

  /// Steps 5-6: bonds on every pair within the gap, then relaxation with the material friction under
  /// recipe.relax_stress.
  void bond_and_relax() {
    rep.isotropic_stress = 0.5 * (sim.axial_stress() + sim.lateral_stress());
    rep.isotropic_stress_target = recipe.isotropic_stress;
    rep.isotropic_stress_error = block_error;
    rep.radius_scale = scale;
    sim.set_masses_from_radii();
    sim.update_lists();
    rep.contact_coordination = mean_contacts(sim);
    rep.bonds = static_cast<std::int64_t>(
        install_bonds(sim, cfg.material, cfg.genesis.bond_gap * cfg.sample.rmin, mix_seed(cfg.seed, 1)));
    if (progress) progress("genesis", 0.75, "bonds installed");
    sim.update_timestep();
    settle(recipe.relax_steps, [&](Simulation& s) { servo_walls(s, recipe.relax_stress, recipe.relax_stress); });
    for (auto& w : sim.walls) w.vel = 0;
  }

  static double mean_contacts(Simulation& s) {
    const auto cnt = s.contact_counts(false);
    double sum = 0;
    for (int c : cnt) sum += c;
    return cnt.empty() ? 0 : sum / cnt.size();
  }

  /// Step 7: the sample's quality record.
  void measure() {
    // genesis breaks (if any) are not test cracks; count them (a sound sample has none)
    rep.genesis_cracks = static_cast<std::int64_t>(sim.cracks.size());
    sim.cracks.clear();
    rep.particles = static_cast<std::int64_t>(sim.particles.size());
    rep.porosity = sim.porosity();
    sim.update_lists();
    rep.coordination = mean_contacts(sim);
    if (!sim.particles.r.empty()) {
      rep.radius_min = *std::min_element(sim.particles.r.begin(), sim.particles.r.end());
      rep.radius_max = *std::max_element(sim.particles.r.begin(), sim.particles.r.end());
    }
    rep.largest_void_radius = largest_void_radius(sim);
    rep.locked_in_bond_stress_ratio = max_bond_stress_ratio(sim);
    rep.steps = steps;
    rep.known = true;
  }
};

}  // namespace

GenesisReport run_genesis(Simulation& sim, const Config& cfg, const ProgressFn& progress) {
  GenesisRun g{sim, cfg, progress, {}, {}, {}};
  g.place();
  const double saved_mu = sim.params.friction;
  sim.params.friction = cfg.genesis.friction;
  g.expand();
  const bool stress_ok = g.install_stress(0.3, 0.5);
  if (stress_ok) g.eliminate_floaters();
  sim.params.friction = saved_mu;
  g.bond_and_relax();
  g.measure();
  GenesisReport& rep = g.rep;
  // the promises every sample keeps: every documented tolerance (docs/model.md "Genesis quality")
  std::vector<std::string> failed;
  if (!rep.converged) {
    std::ostringstream os;
    os << "the isotropic stress did not converge within genesis.max_steps = " << g.recipe.max_steps << " ("
       << rep.isotropic_stress_error << " relative error; genesis.stress_tolerance = " << cfg.genesis.stress_tolerance << ")";
    failed.push_back(os.str());
  }
  for (const auto& f : genesis_quality_failures(rep, cfg)) failed.push_back(f);
  rep.converged = failed.empty();
  for (const auto& f : failed) rep.failures += (rep.failures.empty() ? "" : "; ") + f;
  sim.genesis = rep.quality();
  if (!failed.empty() && !cfg.genesis.keep_failed)
    throw GenesisError("genesis: the sample misses its quality tolerances: " + rep.failures +
                       " (genesis.keep_failed keeps it, marked converged: false)");
  if (progress) progress("genesis", 1.0, failed.empty() ? "sample ready" : "sample kept, quality tolerances missed");
  return rep;
}

std::vector<std::string> genesis_quality_failures(const GenesisQuality& q, const Config& cfg, const GenesisTolerances& tol) {
  std::vector<std::string> out;
  auto fail = [&](auto&&... parts) {
    std::ostringstream os;
    (os << ... << parts);
    out.push_back(os.str());
  };
  const double asked_ratio = cfg.sample.radius_ratio, rmin = cfg.sample.rmin;
  const double ratio = q.radius_min > 0 ? q.radius_max / q.radius_min : 0;
  const double bpp = q.particles ? 2.0 * q.bonds / q.particles : 0;
  const double rmax_asked = rmin * asked_ratio;
  const double across = std::min(cfg.sample.width, cfg.sample.height) / (2 * rmax_asked);
  if (across < tol.min_diameters_across)
    fail("sample.width / (2 Rmax) = ", across, " largest particles across the narrower side < ", tol.min_diameters_across,
         " (sample.rmin, sample.radius_ratio too coarse for the sample)");
  if (ratio > asked_ratio * (1 + tol.radius_ratio_slack) || ratio < asked_ratio * (1 - tol.radius_ratio_shortfall))
    fail("radius ratio ", ratio, " against sample.radius_ratio ", asked_ratio, " (tolerance -",
         tol.radius_ratio_shortfall * 100, " %)");
  if (std::fabs(q.radius_min / rmin - 1) > tol.radius_min_deviation)
    fail("smallest radius ", q.radius_min, " m against sample.rmin ", rmin, " m (tolerance ", tol.radius_min_deviation * 100, " %)");
  if (q.radius_scale < tol.radius_scale_min || q.radius_scale > tol.radius_scale_max)
    fail("radius scale ", q.radius_scale, " outside [", tol.radius_scale_min, ", ", tol.radius_scale_max, "]");
  if (q.isotropic_stress_error > cfg.genesis.stress_tolerance)
    fail("isotropic stress error ", q.isotropic_stress_error, " > genesis.stress_tolerance ", cfg.genesis.stress_tolerance);
  if (q.porosity < tol.porosity_min || q.porosity > tol.porosity_max)
    fail("porosity ", q.porosity, " outside [", tol.porosity_min, ", ", tol.porosity_max, "]");
  if (q.contact_coordination < tol.contact_coordination_min)
    fail("contact coordination ", q.contact_coordination, " at bonding < ", tol.contact_coordination_min);
  if (bpp < tol.bonds_per_particle_min || bpp > tol.bonds_per_particle_max)
    fail("bonds per particle ", bpp, " outside [", tol.bonds_per_particle_min, ", ", tol.bonds_per_particle_max, "]");
  if (q.largest_void_radius > tol.max_void_radius_rmax * rmax_asked)
    fail("largest void radius ", q.largest_void_radius, " m > ", tol.max_void_radius_rmax, " Rmax = ",
         tol.max_void_radius_rmax * rmax_asked, " m");
  if (q.floaters_removed > tol.max_floater_fraction * q.placed)
    fail(q.floaters_removed, " floaters removed of ", q.placed, " placed (> ", tol.max_floater_fraction * 100, " %)");
  if (q.locked_in_bond_stress_ratio > tol.max_locked_in_bond_stress_ratio)
    fail("locked-in bond stress ratio ", q.locked_in_bond_stress_ratio, " > ", tol.max_locked_in_bond_stress_ratio);
  return out;
}

void check_genesis_quality(const GenesisQuality& q, const Config& cfg, const GenesisTolerances& tol) {
  const auto f = genesis_quality_failures(q, cfg, tol);
  if (!q.known) throw GenesisError("genesis quality: the sample has no quality record");
  if (!f.empty()) throw GenesisError("genesis quality: " + f.front());
}

double largest_void_radius(const Simulation& sim) {
  const auto& P = sim.particles;
  const double xl = sim.walls[kLeft].pos, xr = sim.walls[kRight].pos;
  const double yb = sim.walls[kBottom].pos, yt = sim.walls[kTop].pos;
  if (P.size() == 0 || !(xr > xl && yt > yb)) return 0.5 * std::min(xr - xl, yt - yb);
  double rmin = P.r[0], rmax = P.r[0];
  for (double R : P.r) { rmin = std::min(rmin, R); rmax = std::max(rmax, R); }
  // cell list of cell size 2 Rmax
  const double cell = 2 * rmax;
  const int nx = std::max(1, static_cast<int>(std::ceil((xr - xl) / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil((yt - yb) / cell)));
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(nx) * ny);
  auto cx_of = [&](double x) { return std::min(nx - 1, std::max(0, static_cast<int>((x - xl) / cell))); };
  auto cy_of = [&](double y) { return std::min(ny - 1, std::max(0, static_cast<int>((y - yb) / cell))); };
  for (std::size_t k = 0; k < P.size(); ++k) grid[static_cast<std::size_t>(cy_of(P.y[k])) * nx + cx_of(P.x[k])].push_back(static_cast<int>(k));
  // clearance (distance to the nearest particle surface or wall) on a grid of spacing h = Rmin/4: the
  // largest grid clearance is the largest empty circle's radius less at most h/sqrt(2)
  const double h = 0.25 * rmin;
  double best = 0;
  for (double y = yb + 0.5 * h; y < yt; y += h)
    for (double x = xl + 0.5 * h; x < xr; x += h) {
      double c = std::min(std::min(x - xl, xr - x), std::min(y - yb, yt - y));
      if (c <= best) continue;
      const int cx = cx_of(x), cy = cy_of(y);
      // rings of cells around the point; a particle in ring k (k >= 1) is at least (k - 1)*cell away
      for (int k = 0; k <= std::max(nx, ny); ++k) {
        if (k >= 1 && (k - 1) * cell - rmax >= c) break;
        for (int yy = cy - k; yy <= cy + k; ++yy) {
          if (yy < 0 || yy >= ny) continue;
          const bool edge_row = yy == cy - k || yy == cy + k;
          for (int xx = cx - k; xx <= cx + k; xx += (edge_row || k == 0) ? 1 : 2 * k) {
            if (xx < 0 || xx >= nx) continue;
            for (int q : grid[static_cast<std::size_t>(yy) * nx + xx])
              c = std::min(c, std::hypot(P.x[q] - x, P.y[q] - y) - P.r[q]);
          }
        }
        if (c <= best) break;
      }
      best = std::max(best, c);
    }
  return best;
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
