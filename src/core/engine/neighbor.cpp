// pcc_lab core: cell-grid neighbour search, O(N) per rebuild.
#include "pcc_lab/engine/neighbor.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace pcc {

void Adjacency::build(std::size_t n, const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b,
                      const std::vector<std::uint8_t>* active) {
  start.assign(n + 1, 0);
  const std::size_t m = a.size();
  for (std::size_t k = 0; k < m; ++k) {
    if (active && !(*active)[k]) continue;
    ++start[a[k] + 1];
    ++start[b[k] + 1];
  }
  for (std::size_t p = 0; p < n; ++p) start[p + 1] += start[p];
  ref.assign(start[n], 0);
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < m; ++k) {
    if (active && !(*active)[k]) continue;
    ref[fill[a[k]]++] = static_cast<std::int32_t>(2 * k);
    ref[fill[b[k]]++] = static_cast<std::int32_t>(2 * k + 1);
  }
}

namespace {
struct Grid {
  double xmin, ymin, cell;
  int nx, ny;
};

Grid make_grid(const Particles& p, double cell) {
  Grid g;
  const std::size_t n = p.size();
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  if (n) {
    xmin = xmax = p.x[0];
    ymin = ymax = p.y[0];
    for (std::size_t k = 1; k < n; ++k) {
      xmin = std::min(xmin, p.x[k]);
      xmax = std::max(xmax, p.x[k]);
      ymin = std::min(ymin, p.y[k]);
      ymax = std::max(ymax, p.y[k]);
    }
  }
  g.xmin = xmin;
  g.ymin = ymin;
  g.cell = cell;
  g.nx = std::max(1, static_cast<int>((xmax - xmin) / cell) + 1);
  g.ny = std::max(1, static_cast<int>((ymax - ymin) / cell) + 1);
  // guard against absurd grids (exploded samples): cap the cell count
  while (static_cast<double>(g.nx) * g.ny > 4.0 * n + 1024) {
    g.cell *= 2;
    g.nx = std::max(1, static_cast<int>((xmax - xmin) / g.cell) + 1);
    g.ny = std::max(1, static_cast<int>((ymax - ymin) / g.cell) + 1);
  }
  return g;
}

inline int cell_of(const Grid& g, double x, double y, int& cx, int& cy) {
  cx = std::min(g.nx - 1, std::max(0, static_cast<int>((x - g.xmin) / g.cell)));
  cy = std::min(g.ny - 1, std::max(0, static_cast<int>((y - g.ymin) / g.cell)));
  return cy * g.nx + cx;
}
}  // namespace

namespace {
// Index of cell (x, y) along the Hilbert curve that fills the 2^order x 2^order square (the classic
// xy -> d conversion: per level, the quadrant's offset, then rotate/flip the frame into the sub-curve's).
std::uint64_t hilbert_index(std::uint32_t x, std::uint32_t y, int order) {
  std::uint64_t d = 0;
  for (std::uint32_t s = 1u << (order - 1); s > 0; s >>= 1) {
    const std::uint32_t rx = (x & s) ? 1u : 0u, ry = (y & s) ? 1u : 0u;
    d += static_cast<std::uint64_t>(s) * s * ((3u * rx) ^ ry);
    if (ry == 0) {
      if (rx == 1) {
        x = s - 1 - (x & (s - 1)) + (x & ~(s - 1));
        y = s - 1 - (y & (s - 1)) + (y & ~(s - 1));
      }
      std::swap(x, y);
    }
  }
  return d;
}
}  // namespace

std::size_t NeighborSearch::memory_bytes() const {
  return (x0_.capacity() + y0_.capacity() + r0_.capacity()) * sizeof(double) +
         (cell_start_.capacity() + cell_items_.capacity()) * sizeof(std::int32_t);
}

std::vector<std::uint64_t> spatial_keys(const Particles& p, double cell, SpatialCurve curve) {
  Grid g = make_grid(p, cell);
  const std::size_t n = p.size();
  // the long side of the box runs along the curve's first two quadrants (y for a standing sample), so
  // the cells of the box form one contiguous run of the curve
  const bool transpose = g.nx > g.ny;
  int order = 1;
  while ((1 << order) < std::max(g.nx, g.ny)) ++order;
  std::vector<std::uint64_t> key(n);
  for (std::size_t k = 0; k < n; ++k) {
    int cx, cy;
    cell_of(g, p.x[k], p.y[k], cx, cy);
    const auto ux = static_cast<std::uint32_t>(transpose ? cy : cx), uy = static_cast<std::uint32_t>(transpose ? cx : cy);
    if (curve == SpatialCurve::hilbert) key[k] = hilbert_index(ux, uy, order);
    else key[k] = static_cast<std::uint64_t>(cy) * g.nx + ((cy % 2 == 0) ? cx : g.nx - 1 - cx);  // serpentine rows
  }
  return key;
}

std::vector<int> spatial_order(const Particles& p, double cell, SpatialCurve curve) {
  const std::vector<std::uint64_t> key = spatial_keys(p, cell, curve);
  const std::size_t n = p.size();
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  // ties (one cell) by the stable id: the order is a function of the state, not of the order it came in
  const bool ids = p.id.size() == n;
  std::sort(perm.begin(), perm.end(), [&](int a, int b) {
    if (key[a] != key[b]) return key[a] < key[b];
    if (ids && p.id[a] != p.id[b]) return p.id[a] < p.id[b];
    return a < b;
  });
  return perm;
}

double spatial_disorder(const Particles& p, double cell, SpatialCurve curve) {
  const std::size_t n = p.size();
  if (n < 2) return 0.0;
  const std::vector<std::uint64_t> key = spatial_keys(p, cell, curve);
  std::size_t descents = 0;
  for (std::size_t k = 1; k < n; ++k) descents += key[k] < key[k - 1] ? 1 : 0;
  return static_cast<double>(descents) / static_cast<double>(n - 1);
}

void NeighborSearch::rebuild(const Particles& p, double skin, PairList& pairs) {
  const std::size_t n = p.size();
  skin_ = skin;
  ++builds_;
  double rmax = 0;
  for (std::size_t k = 0; k < n; ++k) rmax = std::max(rmax, p.r[k]);
  Grid g = make_grid(p, 2 * rmax + skin);
  const int ncell = g.nx * g.ny;
  cell_start_.assign(ncell + 1, 0);
  cell_items_.resize(n);
  std::vector<int> cid(n);
  for (std::size_t k = 0; k < n; ++k) {
    int cx, cy;
    cid[k] = cell_of(g, p.x[k], p.y[k], cx, cy);
    ++cell_start_[cid[k] + 1];
  }
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  {
    std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) cell_items_[fill[cid[k]]++] = static_cast<std::int32_t>(k);
  }

  PairList out;
  out.i.reserve(pairs.size() + n);
  out.j.reserve(pairs.size() + n);
  std::vector<std::int32_t> cand;
  std::size_t old = 0;  // merge cursor into the old (sorted) list
  for (std::size_t a = 0; a < n; ++a) {
    cand.clear();
    int cx, cy;
    cell_of(g, p.x[a], p.y[a], cx, cy);
    for (int yy = std::max(0, cy - 1); yy <= std::min(g.ny - 1, cy + 1); ++yy)
      for (int xx = std::max(0, cx - 1); xx <= std::min(g.nx - 1, cx + 1); ++xx) {
        const int c = yy * g.nx + xx;
        for (int q = cell_start_[c]; q < cell_start_[c + 1]; ++q) {
          const std::int32_t b = cell_items_[q];
          if (b <= static_cast<std::int32_t>(a)) continue;
          const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
          const double cut = p.r[a] + p.r[b] + skin;
          if (dx * dx + dy * dy < cut * cut) cand.push_back(b);
        }
      }
    std::sort(cand.begin(), cand.end());
    for (std::int32_t b : cand) {
      out.i.push_back(static_cast<std::int32_t>(a));
      out.j.push_back(b);
      // carry the shear history of a persisting pair
      double fs = 0;
      while (old < pairs.size() &&
             (pairs.i[old] < static_cast<std::int32_t>(a) || (pairs.i[old] == static_cast<std::int32_t>(a) && pairs.j[old] < b)))
        ++old;
      if (old < pairs.size() && pairs.i[old] == static_cast<std::int32_t>(a) && pairs.j[old] == b) fs = pairs.fs[old];
      out.fs.push_back(fs);
    }
  }
  out.fn.assign(out.size(), 0.0);
  pairs = std::move(out);
  x0_ = p.x;
  y0_ = p.y;
  r0_ = p.r;
}

}  // namespace pcc
