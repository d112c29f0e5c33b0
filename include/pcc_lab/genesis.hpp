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

#include "pcc_lab/simulation.hpp"

namespace pcc {

struct GenesisReport {
  std::size_t placed = 0, floaters_removed = 0, particles = 0, bonds = 0;
  double porosity = 0;             ///< area porosity inside the walls after genesis [-]
  double coordination = 0;         ///< mean overlapping ball-ball contacts per particle after relaxation
  double isotropic_stress = 0;     ///< stress reached before bonding [Pa]
  std::int64_t steps = 0;
};

using ProgressFn = std::function<void(const std::string& phase, double fraction, const std::string& detail)>;

/// Seeded 64-bit mixing so that independent streams (geometry, strengths) follow from one seed.
std::uint64_t mix_seed(std::int64_t seed, std::uint64_t stream);

/// Build a bonded sample in `sim` (replaces its particles and bonds).
GenesisReport run_genesis(Simulation& sim, const ProgressFn& progress = {});

/// Install parallel bonds on all pairs with gap <= max_gap (contacts), drawing strengths from the
/// config's distributions with the given RNG stream. Returns the number of bonds added.
std::size_t install_bonds(Simulation& sim, double max_gap, std::uint64_t rng_seed);

}  // namespace pcc
