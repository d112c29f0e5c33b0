// pcc_lab core: material genesis (PFC-style, Potyondy & Cundall 2004 Sec. 3.1):
//   1. radii uniform in [Rmin, ratio*Rmin]; count from the target porosity;
//   2. random non-overlapping placement at a fraction of the radius inside the box of four walls;
//   3. radius expansion, then a radius servo to a small isotropic stress;
//   4. floater removal (fewer than genesis.min_contacts neighbours within the bond gap, walls included);
//   5. parallel bonds on every ball-ball pair with gap <= bond_gap*Rmin (every contact), strengths from
//      truncated normals;
//   6. relaxation with the material friction under a small wall stress.
// Deterministic for a seed.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "pcc_lab/engine/simulation.hpp"

namespace pcc {

/// What genesis reports: the sample's quality record (GenesisQuality, kept by the sample as sim.genesis)
/// plus what only the procedure knows.
struct GenesisReport : GenesisQuality {
  std::int64_t placed = 0;       ///< disks placed before floaters were removed
  double isotropic_stress = 0;   ///< mean wall stress reached before bonding [Pa]
  GenesisQuality quality() const { return *this; }
};

/// Genesis tolerances a sample must meet (docs/model.md "Genesis quality"); checked by
/// check_genesis_quality, which throws GenesisError naming the first one missed.
struct GenesisTolerances {
  double radius_ratio_slack = 1e-9;  ///< radius_ratio <= sample.radius_ratio*(1 + slack)
  double radius_scale_min = 0.95, radius_scale_max = 1.05;  ///< Rmin actual within 5 % of sample.rmin
  double porosity_min = 0.13, porosity_max = 0.20;  ///< dense 2D polydisperse packing
  double bonds_per_particle_min = 3.6, bonds_per_particle_max = 4.6;
  double max_floater_fraction = 0.05;  ///< removed floaters / placed
  // seed-to-seed spread over seeds 1-20 at the default resolution (test GenesisSeeds)
  double porosity_spread = 0.015;           ///< max - min porosity (measured 0.0085-0.0131 in three rounding realisations)
  double bonds_per_particle_spread = 0.15;  ///< max - min bonds per particle (measured 0.093)
};
using ProgressFn = std::function<void(const std::string& phase, double fraction, const std::string& detail)>;

/// Seeded 64-bit mixing so that independent streams (geometry, strengths) follow from one seed.
std::uint64_t mix_seed(std::int64_t seed, std::uint64_t stream);

/// Build a bonded sample in `sim` (replaces its particles and bonds) and record its quality in
/// sim.genesis. Throws GenesisError (CLI exit 3) if the isotropic stress did not converge or the sample
/// misses the tolerances (check_genesis_quality).
GenesisReport run_genesis(Simulation& sim, const Config& cfg, const ProgressFn& progress = {});

/// Throws GenesisError naming the first tolerance the sample misses.
void check_genesis_quality(const GenesisReport& rep, const Config& cfg, const GenesisTolerances& tol = {});

/// Largest bond stress over strength among intact bonds (P&C 2004 Eq. 6 stresses): the locked-in stress.
double max_bond_stress_ratio(const Simulation& sim);

/// Install parallel bonds on all pairs with gap <= max_gap (contacts), drawing strengths from the
/// config's distributions with the given RNG stream. Returns the number of bonds added.
std::size_t install_bonds(Simulation& sim, const MaterialConfig& mat, double max_gap, std::uint64_t rng_seed);

}  // namespace pcc
