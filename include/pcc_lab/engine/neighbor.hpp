// pcc_lab core: neighbour search. A cell grid (cell size = largest diameter + skin) gives, in O(N),
// the Verlet list of every pair closer than Ri + Rj + skin. The list carries the pairs' contact history
// (shear force) across rebuilds and is rebuilt when a particle moved, or a radius grew, by skin/2.
#pragma once
#include <cstdint>
#include <vector>

#include "pcc_lab/engine/model.hpp"

namespace pcc {

struct PairList {
  std::vector<std::int32_t> i, j;  ///< i < j, sorted by (i, j)
  std::vector<double> fs;          ///< contact shear force history [N]
  std::vector<double> fn;          ///< last normal force [N] (output)
  std::vector<double> kn, ks;      ///< contact stiffnesses [N/m]
  std::size_t size() const { return i.size(); }
};

/// Compressed adjacency: for particle p, entries [start[p], start[p+1]) of `ref` encode
/// 2*k + side (side 0: p is the pair's i, side 1: p is j). Fixed order -> deterministic sums.
struct Adjacency {
  std::vector<std::int32_t> start, ref;
  void build(std::size_t n, const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
             const std::vector<std::uint8_t>* active = nullptr);
};

class NeighborSearch {
 public:
  /// Rebuild `pairs` for the particles (pairs within cutoff = Ri + Rj + skin), keeping shear history
  /// of pairs that persist. Stores the reference state for needs_rebuild().
  void rebuild(const Particles& p, double skin, PairList& pairs);
  /// Largest move since the last rebuild plus largest radius growth, compared with skin/2.
  double skin() const { return skin_; }
  const std::vector<double>& x0() const { return x0_; }
  const std::vector<double>& y0() const { return y0_; }
  const std::vector<double>& r0() const { return r0_; }
  std::int64_t builds() const { return builds_; }
  void invalidate() { x0_.clear(); }
  /// Restore the reference state of a checkpoint (the list itself is the caller's PairList).
  void restore(double skin, std::vector<double> x0, std::vector<double> y0, std::vector<double> r0, std::int64_t builds) {
    skin_ = skin;
    x0_ = std::move(x0);
    y0_ = std::move(y0);
    r0_ = std::move(r0);
    builds_ = builds;
  }
  bool valid(std::size_t n) const { return x0_.size() == n; }
  /// Heap bytes held (reference state and cell lists).
  std::size_t memory_bytes() const;

 private:
  double skin_ = 0;
  std::vector<double> x0_, y0_, r0_;
  std::vector<std::int32_t> cell_start_, cell_items_;
  std::int64_t builds_ = 0;
};

/// The order particles are kept in (cache locality of the link loops), over cells of a grid on the
/// particles' bounding box:
/// - rows: cell rows bottom to top, alternate rows reversed (a boustrophedon curve). Neighbours are at
///   most about two rows of particles apart, so the engine's packed window (one tile plus the rows its
///   links reach) stays small: the default, measured fastest (docs/benchmark.md).
/// - hilbert: the Hilbert curve; neighbours are near in every direction, but a few pairs across the
///   curve's quadrant boundaries are far apart in index.
enum class SpatialCurve { rows, hilbert };
/// Position of each particle's cell (size `cell` [m]) along the curve.
std::vector<std::uint64_t> spatial_keys(const Particles& p, double cell, SpatialCurve curve = SpatialCurve::rows);
/// Spatial order of particles along the curve, ties (one cell) by stable id: returns a permutation perm
/// with perm[new] = old. It depends on the positions and ids only, never on the order they came in.
std::vector<int> spatial_order(const Particles& p, double cell, SpatialCurve curve = SpatialCurve::rows);
/// Fraction of consecutive particles (in index order) whose keys descend: 0 right after a spatial sort,
/// growing as particles move out of curve order.
double spatial_disorder(const Particles& p, double cell, SpatialCurve curve = SpatialCurve::rows);

}  // namespace pcc
