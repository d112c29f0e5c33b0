// pcc_lab core: the simulation. One cycle (Simulation::step) runs the pipeline in this order:
//   0. fixes: pre_cycle   (the processes installed by run_fixes, fix.hpp: radii, wall velocities, bonds)
//   1. neighbour search   (Verlet list rebuild when needed)            neighbor.cpp
//   2. contacts           (linear contact, friction, no tension)       contact_law.hpp
//   3. bonds              (parallel bonds, breakage -> crack events)   contact_law.hpp
//   4. walls              (ball-wall contacts, wall forces)
//   5. integration        (leapfrog / central difference + Cundall local damping)
//   6. wall motion
//   7. fixes: end_of_cycle (measure, record, decide)
// Parallel: particles are split into contiguous blocks (spatial strips); their number is a function of
// the particle count (block_count, or simulation.blocks), never of the thread count. A block owns the
// contacts and bonds whose both ends lie in it and scatters their forces directly; threads share out the
// blocks; the few items that cross blocks are done serially after, in a fixed order. Every particle thus
// sums its forces in the same order on 1 or N threads: a seed gives bit-identical results for any
// thread count (test: ThreadCount.* in test_engine.cpp).
// Backends: stages 2-5 run on the engine backend chosen at run time (simulation.backend: scalar, avx2,
// avx512; src/core/engine/backend_*.cpp), each an instantiation of the one set of laws in contact_law.hpp over
// the same chunks of links through the one link driver (link_driver.hpp): every backend gives the same bits
// (test: Backends.* in test_engine.cpp). The wall servo is not a stage: fixes call it (servo.hpp).
// Every process (genesis, corrosion, the tests) is a fix (fix.hpp) run by run_fixes, the one loop around step().
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/engine/fix.hpp"
#include "pcc_lab/engine/model.hpp"
#include "pcc_lab/engine/neighbor.hpp"

namespace pcc {

/// A run that went numerically unstable (NaN, runaway motion). The message says where and why.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A sample that failed genesis (isotropic stress not reached, tolerances missed): CLI exit 3.
struct GenesisError : NumericalError {
  using NumericalError::NumericalError;
};

/// Quality record of a generated sample (genesis.hpp fills it; sample files carry it as /genesis, the JSON as
/// `genesis`). Every field is listed once in for_each_field below, which the HDF5 writer and reader and the
/// JSON use: a new field is one member plus one line there.
struct GenesisQuality {
  bool known = false;             ///< false for samples saved before the record existed
  std::int64_t particles = 0, bonds = 0, steps = 0, floaters_removed = 0, genesis_cracks = 0;
  std::int64_t placed = 0;        ///< disks placed before floaters were removed
  std::int64_t rattlers = 0;      ///< floaters left in place after the last pass (unbonded or partly bonded)
  double radius_min = 0, radius_max = 0;  ///< [m]
  double porosity = 0;            ///< [-]
  double coordination = 0;        ///< overlapping ball-ball contacts per particle after relaxation [-]
  double contact_coordination = 0;  ///< overlapping ball-ball contacts per particle at bonding (the packing's) [-]
  double largest_void_radius = 0;   ///< radius of the largest empty circle inside the walls [m]
  double locked_in_bond_stress_ratio = 0;  ///< max over bonds of bond stress / strength [-]
  double isotropic_stress_error = 0;       ///< relative, before bonding [-]
  double isotropic_stress_target = 0;      ///< isotropic stress installed before bonding [Pa]
  double radius_scale = 1;        ///< common radius factor of the isotropic-stress servo [-]
  bool converged = false;         ///< every quality tolerance holds (docs/model.md "Genesis quality")
  std::string failures;           ///< the tolerances missed ("; "-separated, empty when converged)

  /// f(name, member, unit, description) for every stored field, in file order.
  template <class Q, class F> static void for_each_field(Q& q, F&& f) {
    f("particles", q.particles, "-", "particles in the sample");
    f("bonds", q.bonds, "-", "parallel bonds installed");
    f("radius_min_m", q.radius_min, "m", "smallest particle radius");
    f("radius_max_m", q.radius_max, "m", "largest particle radius");
    f("porosity", q.porosity, "-", "2D porosity inside the walls");
    f("coordination", q.coordination, "-", "overlapping ball-ball contacts per particle after relaxation");
    f("contact_coordination", q.contact_coordination, "-", "overlapping ball-ball contacts per particle at bonding");
    f("largest_void_radius_m", q.largest_void_radius, "m", "radius of the largest empty circle inside the walls");
    f("locked_in_bond_stress_ratio", q.locked_in_bond_stress_ratio, "-", "max bond stress / strength");
    f("isotropic_stress_error", q.isotropic_stress_error, "-", "relative error of the installed isotropic stress");
    f("isotropic_stress_pa", q.isotropic_stress_target, "Pa", "isotropic stress installed before bonding");
    f("converged", q.converged, "-", "every quality tolerance holds");
    f("failures", q.failures, "-", "quality tolerances missed");
    f("steps", q.steps, "-", "genesis cycles");
    f("placed", q.placed, "-", "disks placed before floater removal");
    f("floaters_removed", q.floaters_removed, "-", "floaters removed");
    f("rattlers", q.rattlers, "-", "floaters left in place after the last pass");
    f("radius_scale", q.radius_scale, "-", "common radius factor of the stress servo");
    f("genesis_cracks", q.genesis_cracks, "-", "bonds broken during genesis");
  }
};

/// Contact-model parameters in force during a cycle (SI).
struct ContactParams {
  double thickness = 1.0;        ///< t [m]
  double contact_modulus = 35e9; ///< E* [Pa]
  double stiffness_ratio = 1.0;  ///< kn/ks
  double friction = 0.5;         ///< mu
  double wall_modulus = 35e9;    ///< [Pa]
  double wall_friction = 0.0;
  double damping = 0.7;          ///< local damping alpha
};

/// Everything the engine reads from the lab's configuration (engine_params() builds it from a Config): the
/// contact laws' parameters, the run settings, and the few sample and servo figures the engine needs. The
/// engine never sees the whole Config; the lab layer keeps that.
struct EngineParams : ContactParams {
  SimulationConfig simulation;    ///< time step, damping, skin, blocks, checks, backend, threads (config.hpp)
  double density = 2700;          ///< grain density [kg/m^3] (sample.density: the time-step estimate)
  double rmin = 0.27e-3;          ///< minimum radius [m] (sample.rmin: skin, time-step estimate, blow-up check)
  double width = 0.05, height = 0.1;  ///< initial wall box [m] (sample.width, sample.height)
  double servo_gain = 0.5;        ///< wall servo gain [-] (test.servo_gain)
  double servo_max_velocity = 0;  ///< wall servo speed limit [m/s] (test.servo_max_velocity; 0: 0.5 m/s)
};
EngineParams engine_params(const Config& cfg);

/// Macroscopic measurement from the walls.
struct Measurement {
  double width = 0, height = 0;          ///< wall gaps [m]
  double axial_stress = 0;               ///< mean platen stress (compression +) [Pa]
  double lateral_stress = 0;             ///< mean lateral wall stress [Pa]
  double kinetic_energy = 0;             ///< [J]
};

/// Number of particle blocks of the force loops for `particles` particles: `configured` if > 0, else the
/// largest power of two <= particles/4096, at most 16. Results depend on it, not on the thread count.
int block_count(std::size_t particles, int configured = 0);

/// Engine backends this CPU runs, narrowest first ("scalar", then "avx2", "avx512" where present).
std::vector<std::string> available_backends();

/// A holder of per-bond arrays across cycles (Simulation::bond_holders): told when the bonds are put in a
/// new order (order[k]: the old index of the bond now at k), it gathers its arrays the same way.
struct BondHolder {
  virtual ~BondHolder() = default;
  virtual void bonds_reordered(const std::vector<std::size_t>& order) = 0;
};
/// The holders registered with one Simulation: not copied with it (a copy or an assignment keeps its own).
struct BondHolderList : std::vector<BondHolder*> {
  BondHolderList() = default;
  BondHolderList(const BondHolderList&) : std::vector<BondHolder*>() {}
  BondHolderList& operator=(const BondHolderList&) { return *this; }
};

namespace detail {
struct EngineLists;  // src/core/engine/engine_lists.hpp
struct Backend;
/// Owns the engine's loop structures; copies them with the Simulation.
class EngineListsPtr {
 public:
  EngineListsPtr();
  ~EngineListsPtr();
  EngineListsPtr(const EngineListsPtr& o);
  EngineListsPtr& operator=(const EngineListsPtr& o);
  EngineLists* operator->() const { return p_; }
  EngineLists& operator*() const { return *p_; }

 private:
  EngineLists* p_;
};
}  // namespace detail

/// The state of a sample between two cycles: what a checkpoint holds, the arrays the fixes act on, and
/// the cycle's context. Every stored array has one field table (model.hpp: Particles::stored(),
/// Bonds::stored(); CrackEvent::fields()). The cycle that advances it is Simulation.
struct SimState {
  Particles particles;
  Bonds bonds;
  std::array<Wall, 4> walls;
  PairList pairs;
  std::vector<CrackEvent> cracks;
  std::int64_t step_count = 0;
  double time = 0;   ///< [s]
  double dt = 0;     ///< [s]
  // context stamped on new crack events (set by the running fix)
  double context_axial_strain = 0;
  CrackCause context_cause = CrackCause::load;
  /// Quality record of the sample (set by genesis, kept through save/load).
  GenesisQuality genesis;
};

/// The cycle over a SimState: the stage list of the header (step), the fixes it calls, the engine's derived
/// loop structures (neighbour lists, blocks, link chunks) and the measurements. A Simulation is its state
/// (sim.particles, sim.walls, ...) plus these.
class Simulation : public SimState {
 public:
  explicit Simulation(const EngineParams& p);

  EngineParams params;

  // ---- setup ----
  void set_threads(int n);
  int threads() const { return threads_; }
  /// The engine backend in use: "scalar", "avx2" or "avx512" (simulation.backend; "auto" picks the widest
  /// this CPU runs). Every backend gives bit-identical results.
  std::string backend() const;
  /// Switch the backend (name as simulation.backend); throws InputError if this CPU cannot run it.
  void set_backend(const std::string& name);
  /// Critical time step (P&C 2004 / PFC): min over particles of sqrt(m/k_tran) and sqrt(I/k_rot),
  /// k summed over the particle's bonds, listed contacts and walls; times simulation.timestep_safety.
  double critical_timestep();
  /// Use simulation.timestep if set (>0), else the critical step; applies density scaling if enabled.
  void update_timestep();
  /// Reorder particles along spatial_curve (cache locality; neighbor.hpp spatial_order), ties by id;
  /// bonds, pairs (with their contact history) and wall candidates are renumbered, and the bonds put in
  /// (i, j) order (order_bonds).
  void sort_spatially();
  /// Holders of per-bond arrays across cycles (e.g. the creep test's damage), told of every order_bonds.
  /// A copy of the Simulation starts with none (a holder belongs to the object it registered with).
  BondHolderList bond_holders;
  /// The curve of sort_spatially and of the in-run re-sorts (neighbor.hpp; rows unless a benchmark asks).
  SpatialCurve spatial_curve = SpatialCurve::rows;
  /// Keep particles in curve order during a run: at each neighbour-list rebuild, when more than
  /// kSpatialDisorderLimit of consecutive particles are out of curve order, they are re-sorted
  /// (pairs and wall candidates follow with their history; the bonds are put in order again by
  /// order_bonds, the crack log renamed with them). Off by default (genesis, corrosion and flaws hold
  /// per-particle arrays); whoever holds per-particle arrays across cycles sets on_reorder. Particles keep their stable id (particles.id).
  bool keep_spatial_order = false;
  static constexpr double kSpatialDisorderLimit = 0.05;
  /// Called after the particles were re-ordered (perm[new] = old).
  std::function<void(const std::vector<int>& perm)> on_reorder;
  /// Heap bytes held by the engine, per structure (name, bytes): the public state (particles, bonds,
  /// pairs, walls, crack log) and the engine's own lists (neighbour search, packed records, link chunks,
  /// item lists). Capacities, so what the allocator holds, not what is in use.
  std::vector<std::pair<std::string, std::size_t>> memory_breakdown() const;
  /// Spatial sorts so far (sort_spatially and the in-run re-sorts).
  std::int64_t spatial_sorts() const { return spatial_sorts_; }
  /// Drop particles (keep[i] == 0); their bonds go with them.
  void remove_particles(const std::vector<char>& keep);
  /// Call after changing particles/bonds by hand: rebuilds the neighbour list and the adjacency.
  void invalidate();
  /// Call after changing bond geometry, stiffness or strength (corrosion): refreshes the cached
  /// per-bond constants of the hot loop.
  void bonds_changed() { bond_adj_dirty_ = true; need_rebuild_ = true; }
  /// Rebuild the neighbour list and wall candidates now (e.g. before counting contacts).
  void update_lists();
  /// Set masses and inertias from radius and density (m = rho*pi*R^2*t, I = m*R^2/2).
  void set_masses_from_radii();

  // ---- checkpoint ----
  /// Engine state beyond particles, bonds, pairs, walls and cracks that a run needs to continue bit for
  /// bit: the Verlet reference state, the rebuild triggers, the cycle context.
  struct EngineState {
    double skin = 0;
    std::vector<double> x0, y0, r0;  ///< particle state at the last list rebuild [m]
    std::int64_t builds = 0;
    std::array<double, 4> wall_pos0{};
    double wall_moved = 0, max_disp2 = 0, max_v2 = 0;
    bool need_rebuild = true;
    std::int64_t spatial_sorts = 0;
  };
  EngineState engine_state() const;
  /// Continue from a checkpoint: particles, bonds, pairs (with kn, ks), walls (with candidates), cracks,
  /// params, dt, step_count and time must be set first; rebuilds the derived loop structures (blocks,
  /// chunks) without a new neighbour search, so the next cycle is the one the checkpointed run took.
  void restore_engine_state(const EngineState& st);

  // ---- one cycle ----
  /// One cycle: the stages 0-7 of the header. Drivers do not call it in a loop: run_fixes (fix.hpp) does.
  void step();
  /// The fixes in the cycle (installed by run_fixes for its run, in order; not owned).
  std::vector<Fix*> fixes;

  // ---- measurement ----
  Measurement measure() const;
  double width() const { return walls[kRight].pos - walls[kLeft].pos; }
  double height() const { return walls[kTop].pos - walls[kBottom].pos; }
  double axial_stress() const;
  double lateral_stress() const;
  double kinetic_energy() const;
  /// Strain energy stored in intact bonds: Fn^2/(2 kn A) + Fs^2/(2 ks A) + M^2/(2 kn I) [J]
  double bond_strain_energy() const;
  /// Strain energy in linear contacts: Fn^2/(2kn) + Fs^2/(2ks), walls included [J]
  double contact_strain_energy() const;
  /// Ball-ball contacts per particle (plus wall contacts if with_walls); a pair counts when its gap
  /// is at most max_gap [m] (0: overlapping pairs only). Uses the current neighbour list.
  std::vector<int> contact_counts(bool with_walls, double max_gap = 0.0) const;
  std::size_t intact_bonds() const { return bonds.count_intact(); }
  std::size_t count_cracks(CrackMode m) const;
  std::int64_t neighbor_builds() const { return search_.builds(); }
  /// Area fraction of voids inside the walls: 1 - sum(pi R^2)/(W*H).
  double porosity() const;

 private:
  /// Put the bonds in (i, j) order of their ends, so that the link chunks (in order of the first particle)
  /// read and write the bond state of consecutive bonds with one load and store instead of gathers. The
  /// crack log and every registered BondHolder follow; the physics is unchanged (a bond's forces are
  /// added in link order, which does not depend on its index). A bond's index is its name in the crack
  /// log and in files: a result names bonds in the order its file holds them.
  void order_bonds();
  // The cycle: lists (serial), then inside one parallel region: per block (one thread each), tile by
  // tile along the particle index: packed state, contacts and bonds, walls, and the integration of the
  // particles whose resultant is complete; serially the boundary items, crack events and wall sums;
  // per block the integration of the particles the boundary items touch; wall motion.
  struct WallSum {
    double force = 0, shear = 0, stiffness = 0;
    int contacts = 0;
  };
  struct Red {  // per block: largest displacement^2, radius growth, speed^2, spin; sum of v - v
    double md2 = 0, mdr = 0, mv2 = 0, mw = 0, probe = 0;
  };
  void stage_neighbors();
  void stage_block_forces();
  void stage_boundary();
  void stage_integrate();
  void stage_move_walls();
  void pack_range(std::int64_t p0, std::int64_t p1);
  void walls_range(int w, std::int32_t c0, std::int32_t c1, WallSum& s);
  void integrate_range(std::int64_t p0, std::int64_t p1, Red& r);
  void record_break(std::int32_t k, CrackMode mode, std::vector<CrackEvent>& events);
  void build_chunks();

  void permute_particles(const std::vector<int>& perm);  // perm[new] = old; keeps all history
  std::int64_t spatial_sorts_ = 0;
  void rebuild_lists();   // neighbour search, wall candidates, then derive_lists()
  void derive_lists();    // blocks, item partition, chunks of links, tiles, inverse masses
  void check_blowup();

  NeighborSearch search_;
  bool bond_adj_dirty_ = true;
  bool need_rebuild_ = true;
  int threads_ = 1;
  int nblk_ = 1;  // particle blocks (block_count), set when the lists are rebuilt
  // particle blocks (one per thread) and the items whose both ends lie in one block; the rest are
  // boundary items, processed serially after the blocks
  std::vector<std::int64_t> block_start_;
  std::vector<std::vector<std::int32_t>> pair_blocks_, bond_blocks_;
  std::vector<std::int32_t> pair_boundary_, bond_boundary_;
  // the loop structures of the force stage (chunks of links, tiles, packed records: engine_lists.hpp)
  // and the backend that runs them (simulation.backend)
  detail::EngineListsPtr L_;
  const detail::Backend* backend_;
  void links(int blk, std::size_t c0, std::size_t c1, std::vector<CrackEvent>& events);
  void integrate_run(std::int64_t p0, std::int64_t p1, double* F, Red& r);  // F: the records of p0, p0+1, ...
  std::vector<std::vector<CrackEvent>> block_events_;  // per block + one for the boundary
  double max_disp2_ = 0, max_v2_ = 0;
  std::vector<double> inv_m_, inv_I_;  // 1/m, 1/I (refreshed with the lists)
  std::vector<Red> red_;     // per-block maxima of the integration stage
  std::vector<std::array<WallSum, 4>> wall_part_;  // per block: wall sums of the cycle
  double wall_moved_ = 0;    // largest wall travel since the last rebuild [m]
  std::array<double, 4> wall_pos0_{};
};

}  // namespace pcc
