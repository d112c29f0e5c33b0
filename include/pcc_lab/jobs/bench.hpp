// pcc_lab core: the shared peer benchmark case (../shared/bench/peer-2d-bonded): the same 10 000 disks,
// 20 786 bonds and wall loading that LAMMPS, ESyS-Particle and Yade run, in our engine with the full
// parallel-bond model (normal, shear, moment, breakage check every step; strengths set out of reach, as
// the peers' bonds are unbreakable).
#pragma once
#include <nlohmann/json.hpp>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pcc {

struct BenchResult {
  int threads = 1;
  std::size_t particles = 0, bonds = 0;
  std::int64_t steps = 0;
  double loop_seconds = 0;
  double ns_per_particle_step = 0, ns_per_bond_step = 0;
  std::int64_t neighbor_builds = 0;
  double final_axial_strain = 0, top_wall_force = 0;
  std::size_t intact_bonds = 0;
  int tile = 1;
  double peak_rss_mb = 0;  ///< peak resident memory of the process [MB]
  std::string backend;     ///< engine backend that ran (scalar, avx2, avx512)
  std::int64_t spatial_sorts = 0;  ///< sorts of the particle order (the setup one and any in the loop)
  std::vector<std::pair<std::string, std::size_t>> memory;  ///< engine heap by structure, at the end [B]
};

/// Case directory holds packing.txt (x y r), bonds.txt (i j r0) and walls.in (ybot, ytop0, H0).
/// Reduced units of the case: density 1 (mass = pi r^2), kn = 1e5, friction 0.5, dt = 2e-4,
/// top wall at strain rate 2.5e-3. tile K > 1 runs K x K copies of the case side by side (shifted by the
/// packing's width and the wall gap; no bonds between copies; one pair of walls over the whole stack).
/// backend: simulation.backend (auto, scalar, avx2, avx512). order: the particle order, "rows" (the
/// engine's default) or "hilbert" (neighbor.hpp SpatialCurve), kept through the loop as in a test.
BenchResult run_peer_bench(const std::string& dir, int threads, std::int64_t steps, int tile = 1,
                           const std::string& backend = "auto", const std::string& order = "rows");

/// The `pcc_lab bench` JSON of a result (`order`: the particle order it ran with).
nlohmann::ordered_json bench_json(const BenchResult& r, const std::string& order);

}  // namespace pcc
