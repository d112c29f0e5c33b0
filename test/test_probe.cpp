// Virtual NMR porosity probe (probe.hpp): hand-built packings with analytic porosities, cement areas,
// pore sizes and T2.
#include <gtest/gtest.h>

#include "helpers.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/pcc/probe.hpp"
#include "pcc_lab/engine/simulation.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 1e-3;  // disk radius of the lattices [m]

pcc::Config probe_config() {
  pcc::Config c;
  c.sample.rmin = kR;
  c.output.progress = false;
  c.simulation.threads = 1;
  return c;
}

void set_box(pcc::Simulation& s, double x0, double y0, double x1, double y1) {
  s.walls[pcc::kLeft].pos = x0;
  s.walls[pcc::kRight].pos = x1;
  s.walls[pcc::kBottom].pos = y0;
  s.walls[pcc::kTop].pos = y1;
}

void add_disk(pcc::Simulation& s, double x, double y, double R) {
  const double m = 2650.0 * kPi * R * R;
  s.particles.add(x, y, R, m, 0.5 * m * R * R, static_cast<std::int64_t>(s.particles.size()));
}

/// n x n touching disks of radius kR on a square lattice in the box [0, 2Rn]^2 (exact fit).
/// skip(i, j) leaves a lattice site empty. Returns the particle index of each site (-1 if empty).
template <class Skip>
std::vector<int> square_packing(pcc::Simulation& s, int n, Skip skip) {
  std::vector<int> idx(n * n, -1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (skip(i, j)) continue;
      idx[j * n + i] = static_cast<int>(s.particles.size());
      add_disk(s, kR + 2 * kR * i, kR + 2 * kR * j, kR);
    }
  set_box(s, 0, 0, 2 * kR * n, 2 * kR * n);
  return idx;
}
std::vector<int> square_packing(pcc::Simulation& s, int n) {
  return square_packing(s, n, [](int, int) { return false; });
}

void bond(pcc::Simulation& s, int a, int b, double lambda = 1.0) {
  const double rbar = lambda * std::fmin(s.particles.r[a], s.particles.r[b]);
  s.bonds.add(a, b, rbar, 1e13, 1e13, 1e8, 1e8, s.params.thickness);
}

/// Horizontal bonds between all row neighbours. Their bands (2R x 2R) do not overlap each other:
/// each covers the lower half of the pore cell above it and the upper half of the one below.
int bond_rows(pcc::Simulation& s, const std::vector<int>& idx, int n, double lambda = 1.0) {
  int nb = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = idx[j * n + i], b = idx[j * n + i + 1];
      if (a < 0 || b < 0) continue;
      bond(s, a, b, lambda);
      ++nb;
    }
  return nb;
}

/// Regular lattices alias with the regular pixel grid (moire): the pixel-centre sampling error repeats
/// coherently on every disk. Commensurate or coarse grids are off by percents (R = 8 pixels exactly:
/// -13 % porosity on the square lattice; R/35.5: -9 % on the small lambda = 0.5 cement areas).
/// Random packings average the error out (RandomPackingDefaultPixel checks the default Rmin/8 there);
/// the lattice tests use R/33.3, fine and incommensurate, where the aliasing is below 0.2 %.
pcc::ProbeConfig fine_pixels() {
  pcc::ProbeConfig c;
  c.pixel_size = kR / 33.3;
  return c;
}

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

using pcc_test::error_of;

}  // namespace

// 1. Lattices without bonds: the porosity of the infinite packing.
TEST(Probe, SquarePackingPorosity) {
  pcc::Simulation s(engine_params(probe_config()));
  square_packing(s, 12);
  const auto m = pcc::measure_porosity(s, fine_pixels());
  const double n_exact = 1.0 - kPi / 4.0;
  EXPECT_NEAR(m.porosity, n_exact, 0.01 * n_exact);
  EXPECT_NEAR(m.porosity, s.porosity(), 0.01 * n_exact);  // the analytic disk porosity of Simulation
  EXPECT_NEAR(m.pixel_dx, kR / 33.3, 0.01 * kR / 33.3);  // box / whole number of pixels
  EXPECT_EQ(m.nx, static_cast<int>(std::ceil(24 * 33.3)));
  EXPECT_NEAR(pcc::measure_porosity(s, {}).pixel_dx, kR / 8, 1e-12);  // default pixel = Rmin/8
  EXPECT_DOUBLE_EQ(m.box_area, (24 * kR) * (24 * kR));
  EXPECT_NEAR(m.solid_area + m.pore_area, m.box_area, 1e-12 * m.box_area);
  EXPECT_DOUBLE_EQ(m.cement_area, 0.0);
  EXPECT_LT(m.seal_area, 1e-4 * m.box_area);
  EXPECT_TRUE(std::isnan(m.damage_vs_reference));
  // 11 x 11 interior pore cells + 44 half cells on the edges + 4 corner quarters, separated at the
  // contact points (the contact seals keep them apart at any grid alignment)
  EXPECT_EQ(m.pores, 11 * 11 + 4 * 11 + 4);
  for (double f : {7.7, 8.0, 8.3, 9.1, 10.37, 16.3}) {
    pcc::ProbeConfig c;
    c.pixel_size = kR / f;
    EXPECT_EQ(pcc::measure_porosity(s, c).pores, 11 * 11 + 4 * 11 + 4) << "pixel R/" << f;
  }
}

TEST(Probe, RandomPackingDefaultPixel) {
  // random non-overlapping disks, radii in [R, 1.66 R], away from the walls: at the default pixel
  // (Rmin/8) the grain area matches sum(pi R^2)
  pcc::Simulation s(engine_params(probe_config()));
  const double W = 0.03, H = 0.03;
  std::uint64_t st = 12345;
  auto u = [&] {
    st = st * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(st >> 11) * (1.0 / 9007199254740992.0);
  };
  double area = 0;
  for (int tries = 0; tries < 100000 && s.particles.size() < 60; ++tries) {
    const double R = kR * (1 + 0.66 * u());
    const double x = R + (W - 2 * R) * u(), y = R + (H - 2 * R) * u();
    bool ok = true;
    for (std::size_t k = 0; k < s.particles.size() && ok; ++k)
      ok = std::hypot(x - s.particles.x[k], y - s.particles.y[k]) > R + s.particles.r[k];
    if (!ok) continue;
    add_disk(s, x, y, R);
    area += kPi * R * R;
  }
  set_box(s, 0, 0, W, H);
  ASSERT_EQ(s.particles.size(), 60u);
  const auto m = pcc::measure_porosity(s, {});
  EXPECT_NEAR(m.grain_area, area, 0.003 * area);
  EXPECT_NEAR(m.porosity, s.porosity(), 0.003 * (1 - s.porosity()));
  EXPECT_DOUBLE_EQ(m.seal_area, 0.0);  // nothing touches
}

TEST(Probe, HexagonalPackingPorosity) {
  // rectangular unit cell 2R x 2*sqrt(3)R holds two disks; the box is a whole number of cells and the
  // disks crossing the walls are clipped, so the box porosity is the lattice's 1 - pi/(2 sqrt 3)
  pcc::Simulation s(engine_params(probe_config()));
  const int cx = 10, cy = 6;
  const double a = 2 * kR, hrow = std::sqrt(3.0) * kR;
  for (int j = -1; j <= 2 * cy + 1; ++j)
    for (int i = -1; i <= cx + 1; ++i) add_disk(s, a * i + ((j % 2 + 2) % 2) * kR, hrow * j, kR);
  set_box(s, 0, 0, cx * a, 2 * cy * hrow);
  const auto m = pcc::measure_porosity(s, fine_pixels());
  const double n_exact = 1.0 - kPi / (2.0 * std::sqrt(3.0));
  EXPECT_NEAR(m.porosity, n_exact, 0.01 * n_exact);
}

// 2. Intact bonds, lambda = 1, touching equal disks: each band adds 4R^2 - pi R^2 of cement.
TEST(Probe, IntactBondsCementArea) {
  pcc::Simulation s(engine_params(probe_config()));
  const int n = 12;
  const auto idx = square_packing(s, n);
  const auto bare = pcc::measure_porosity(s, fine_pixels());
  const int nb = bond_rows(s, idx, n);
  const auto m = pcc::measure_porosity(s, fine_pixels());
  const double per_bond = (4.0 - kPi) * kR * kR;
  EXPECT_EQ(nb, n * (n - 1));
  EXPECT_NEAR(m.cement_area, nb * per_bond, 0.02 * nb * per_bond);
  const double drop = bare.porosity - m.porosity;
  const double drop_exact = nb * per_bond / m.box_area;
  EXPECT_NEAR(drop, drop_exact, 0.02 * drop_exact);
  EXPECT_NEAR(m.grain_area, bare.grain_area, 1e-12);

  // lambda = 0.5 on every row and column neighbour: the bands only overlap inside the disks, each
  // adds 2R^2 - 2 * int_{-R/2}^{R/2} sqrt(R^2 - y^2) dy = R^2 (2 - sqrt(3)/2 - pi/3)
  pcc::Simulation h(engine_params(probe_config()));
  const auto id2 = square_packing(h, n);
  int nb2 = bond_rows(h, id2, n, 0.5);
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i < n; ++i, ++nb2) bond(h, id2[j * n + i], id2[(j + 1) * n + i], 0.5);
  const auto m2 = pcc::measure_porosity(h, fine_pixels());
  const double per_bond2 = kR * kR * (2.0 - std::sqrt(3.0) / 2.0 - kPi / 3.0);
  EXPECT_NEAR(m2.cement_area, nb2 * per_bond2, 0.02 * nb2 * per_bond2);
}

// 3. Corrosion damage D_p = 0.5 on all bonds: porosity up, Eq. 1 against the intact state.
TEST(Probe, CorrodedBondsDamage) {
  pcc::Simulation s(engine_params(probe_config()));
  const int n = 12;
  const auto idx = square_packing(s, n);
  const int nb = bond_rows(s, idx, n);
  const auto intact = pcc::measure_porosity(s, fine_pixels());
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    s.bonds.damage[k] = 0.5;
    s.bonds.update_geometry(k, s.params.thickness);
  }
  const auto m = pcc::measure_porosity(s, fine_pixels(), intact.porosity);
  EXPECT_GT(m.porosity, intact.porosity);
  EXPECT_LT(m.cement_area, intact.cement_area);
  EXPECT_GT(m.damage_vs_reference, 0.0);
  EXPECT_NEAR(m.damage_vs_reference, (m.porosity - intact.porosity) / (1.0 - intact.porosity), 1e-14);
  EXPECT_NEAR(m.porosity_change_vs_reference, (m.porosity - intact.porosity) / intact.porosity, 1e-14);
  EXPECT_DOUBLE_EQ(m.reference_porosity, intact.porosity);
  // the half-width R/2 band between touching disks holds R^2 (2 - sqrt(3)/2 - pi/3) of cement
  const double per_bond = kR * kR * (2.0 - std::sqrt(3.0) / 2.0 - kPi / 3.0);
  EXPECT_NEAR(m.cement_area, nb * per_bond, 0.03 * nb * per_bond);

  // fully dissolved cement (D_p = 1) gives the bare packing back
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    s.bonds.damage[k] = 1.0;
    s.bonds.update_geometry(k, s.params.thickness);
  }
  pcc::Simulation bare(engine_params(probe_config()));
  square_packing(bare, n);
  EXPECT_DOUBLE_EQ(pcc::measure_porosity(s, {}).porosity, pcc::measure_porosity(bare, {}).porosity);
}

TEST(Probe, BrokenBondsChoice) {
  pcc::Simulation s(engine_params(probe_config()));
  const int n = 8;
  const auto idx = square_packing(s, n);
  bond_rows(s, idx, n);
  const auto intact = pcc::measure_porosity(s, {});
  for (auto& v : s.bonds.intact) v = 0;
  pcc::Simulation bare(engine_params(probe_config()));
  square_packing(bare, n);
  // default: a broken bond's cement is pore (the bare packing); as an option it stays solid
  EXPECT_DOUBLE_EQ(pcc::measure_porosity(s, {}).porosity, pcc::measure_porosity(bare, {}).porosity);
  pcc::ProbeConfig keep;
  keep.broken_bonds_are_pore = false;
  EXPECT_DOUBLE_EQ(pcc::measure_porosity(s, keep).porosity, intact.porosity);
}

// 4. Pore sizes: histogram sums, and one square hole of known area in an otherwise solid sample.
TEST(Probe, PoreSizeHistogramAndHole) {
  // square packing with all row and column bonds at lambda = 1: the four bands around each pore cell
  // fill it, the row bands fill the gaps along the bottom and top walls, the column bands those
  // along the side walls; only the four corner gaps (R^2 - pi R^2/4 each) remain. Removing the
  // m x m block of disks at sites [p, p+m) leaves exactly the square [2Rp, 2R(p+m)]^2 empty.
  const int n = 14, p = 4, mm = 5;
  pcc::Simulation s(engine_params(probe_config()));
  auto inside = [&](int i, int j) { return i >= p && i < p + mm && j >= p && j < p + mm; };
  const auto idx = square_packing(s, n, inside);
  bond_rows(s, idx, n);
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i < n; ++i)
      if (idx[j * n + i] >= 0 && idx[(j + 1) * n + i] >= 0) bond(s, idx[j * n + i], idx[(j + 1) * n + i]);
  const auto m = pcc::measure_porosity(s, {});
  EXPECT_DOUBLE_EQ(sum(m.pore_size_counts), m.pores);
  EXPECT_EQ(m.pores_outside_size_range, 0);
  EXPECT_NEAR(sum(m.pore_size_fraction), m.porosity, 1e-12);
  ASSERT_EQ(m.pore_size_edges.size(), m.pore_size_counts.size() + 1);
  EXPECT_EQ(m.pores, 5);  // the hole and the four corner gaps
  int big = 0;
  for (int k = 1; k < m.pores; ++k)
    if (m.pore_areas[k] > m.pore_areas[big]) big = k;
  const double side = 2 * kR * mm, A = side * side;
  const double d_exact = std::sqrt(4.0 * A / kPi);
  const double d = std::sqrt(4.0 * m.pore_areas[big] / kPi);
  EXPECT_NEAR(d, d_exact, 0.05 * d_exact);
  EXPECT_NEAR(m.pore_areas[big], A, 0.01 * A);
  // the hole's diameter lands in the bin that contains it
  int bin = -1;
  for (std::size_t b = 0; b + 1 < m.pore_size_edges.size(); ++b)
    if (d >= m.pore_size_edges[b] && d < m.pore_size_edges[b + 1]) bin = static_cast<int>(b);
  ASSERT_GE(bin, 0);
  EXPECT_GE(m.pore_size_counts[bin], 1.0);
  // an axis-aligned square's pixel perimeter is exact; the pi/4 correction is meant for curved
  // (isotropically oriented) pore walls and shortens a straight one by pi/4
  pcc::ProbeConfig raw;
  raw.perimeter_correction = false;
  const auto mr = pcc::measure_porosity(s, raw);
  EXPECT_NEAR(mr.pore_perimeters[big], 4 * side, 1e-9);
  EXPECT_NEAR(m.pore_perimeters[big], kPi * side, 1e-9);
}

// 5. T2 from 1/T2 = rho2 * P/A.
TEST(Probe, T2Distribution) {
  pcc::Simulation s(engine_params(probe_config()));
  square_packing(s, 12);
  pcc::ProbeConfig lo = fine_pixels(), hi = fine_pixels();
  lo.surface_relaxivity = 5e-6;
  hi.surface_relaxivity = 20e-6;
  const auto a = pcc::measure_porosity(s, lo);
  const auto b = pcc::measure_porosity(s, hi);
  EXPECT_LT(b.t2_logmean, a.t2_logmean);
  EXPECT_NEAR(b.t2_logmean, a.t2_logmean / 4.0, 1e-9 * a.t2_logmean);  // T2 proportional to 1/rho2
  EXPECT_NEAR(sum(a.t2_amplitude), a.porosity, 1e-12);
  EXPECT_NEAR(sum(b.t2_amplitude), b.porosity, 1e-12);
  ASSERT_EQ(a.t2_edges.size(), a.t2_amplitude.size() + 1);
  for (std::size_t k = 0; k + 1 < a.t2_edges.size(); ++k) EXPECT_LT(a.t2_edges[k], a.t2_edges[k + 1]);
  for (int k = 0; k < a.pores; ++k)
    EXPECT_NEAR(a.pore_t2[k], a.pore_areas[k] / (lo.surface_relaxivity * a.pore_perimeters[k]),
                1e-12 * a.pore_t2[k]);
  // T2 grows with pore size: an interior pore cell (area (4 - pi) R^2) relaxes slower than a corner
  // gap ((1 - pi/4) R^2)
  double t2_cell = 0, t2_corner = 0;
  for (int k = 0; k < a.pores; ++k) {
    if (std::fabs(a.pore_areas[k] - (4.0 - kPi) * kR * kR) < 0.05 * kR * kR) t2_cell = a.pore_t2[k];
    if (std::fabs(a.pore_areas[k] - (1.0 - kPi / 4.0) * kR * kR) < 0.02 * kR * kR) t2_corner = a.pore_t2[k];
  }
  EXPECT_GT(t2_cell, t2_corner);
  EXPECT_GT(t2_corner, 0.0);
  // fixed ranges: both measurements on the same axis
  pcc::ProbeConfig fixed = lo;
  fixed.t2_min = 0.1;  // R = 1 mm pores: T2 of seconds to minutes
  fixed.t2_max = 1000.0;
  fixed.histogram_bins = 16;
  const auto f = pcc::measure_porosity(s, fixed);
  ASSERT_EQ(f.t2_edges.size(), 17u);
  EXPECT_DOUBLE_EQ(f.t2_edges.front(), 0.1);
  EXPECT_DOUBLE_EQ(f.t2_edges.back(), 1000.0);
  EXPECT_NEAR(sum(f.t2_amplitude), f.porosity, 1e-12);
  EXPECT_EQ(f.t2_amplitude_below + f.t2_amplitude_above, 0.0);
  EXPECT_EQ(a.t2_amplitude_below + a.t2_amplitude_above, 0.0);  // automatic ranges cover the data
  // a fixed range that misses the slow pores reports them instead of binning them
  fixed.t2_max = 0.99 * a.t2_edges.back();
  fixed.t2_min = std::sqrt(t2_cell * t2_corner);  // between the corner gaps and the pore cells
  const auto g = pcc::measure_porosity(s, fixed);
  EXPECT_GT(g.t2_amplitude_below, 0.0);
  EXPECT_NEAR(sum(g.t2_amplitude) + g.t2_amplitude_below + g.t2_amplitude_above, g.porosity, 1e-12);
  // bulk relaxation: 1/T2 = 1/T2_B + rho2 P/A
  pcc::ProbeConfig bulk = lo;
  bulk.bulk_relaxation_time = 2.5;
  const auto c = pcc::measure_porosity(s, bulk);
  for (int k = 0; k < c.pores; ++k)
    EXPECT_NEAR(1.0 / c.pore_t2[k], 1.0 / a.pore_t2[k] + 1.0 / 2.5, 1e-12 / c.pore_t2[k]);
}

TEST(Probe, PerimeterCorrectionAndT2OfKnownPores) {
  // one disk in an empty box: the pore is the box minus the disk. Its pixel perimeter is the box edge
  // (exact) plus the disk's staircase (8R: the digitised disk's bounding box); the pi/4 correction
  // turns the staircase into the circumference 2 pi R and leaves the box edge alone
  pcc::Simulation s(engine_params(probe_config()));
  const double R = 5 * kR, L = 20 * kR;
  add_disk(s, 0.37 * L, 0.52 * L, R);
  set_box(s, 0, 0, L, L);
  pcc::ProbeConfig raw;
  raw.perimeter_correction = false;
  const auto mr = pcc::measure_porosity(s, raw);
  const auto mc = pcc::measure_porosity(s, {});
  ASSERT_EQ(mr.pores, 1);
  const double h = mr.pixel_dx;
  EXPECT_NEAR(mr.pore_perimeters[0] - 4 * L, 8 * R, 2 * h);
  EXPECT_NEAR(mc.pore_perimeters[0] - 4 * L, 2 * kPi * R, 2 * h);
  // T2 of this pore: A/(rho2 P)
  const double A = L * L - kPi * R * R;
  EXPECT_NEAR(mc.pore_t2[0], A / (10e-6 * (4 * L + 2 * kPi * R)), 0.01 * mc.pore_t2[0]);
}

TEST(Probe, DisksClippedToTheBox) {
  // one disk centred on the bottom-left corner: a quarter of it lies in the box
  pcc::Simulation s(engine_params(probe_config()));
  add_disk(s, 0, 0, 4 * kR);
  set_box(s, 0, 0, 8 * kR, 8 * kR);
  pcc::ProbeConfig fine;
  fine.pixel_size = kR / 16;
  const auto m = pcc::measure_porosity(s, fine);
  const double q = kPi * 16 * kR * kR / 4;
  EXPECT_NEAR(m.grain_area, q, 0.005 * q);
  EXPECT_EQ(m.pores, 1);
}

// 6. Bad input names the field.
TEST(Probe, BadInput) {
  pcc::Simulation s(engine_params(probe_config()));
  square_packing(s, 4);
  auto with = [&](auto setter) {
    pcc::ProbeConfig c;
    setter(c);
    return error_of([&] { pcc::measure_porosity(s, c); });
  };
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.pixel_size = -1e-5; }).find("probe.pixel_size"), std::string::npos);
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.pixel_size = std::nan(""); }).find("probe.pixel_size"),
            std::string::npos);
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.surface_relaxivity = 0; }).find("probe.surface_relaxivity"),
            std::string::npos);
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.surface_relaxivity = -1e-6; }).find("probe.surface_relaxivity"),
            std::string::npos);
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.histogram_bins = 0; }).find("probe.histogram_bins"),
            std::string::npos);
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.t2_min = 1.0, c.t2_max = 0.1; }).find("probe.t2_max"),
            std::string::npos);
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.pixel_size = 1e-9; }).find("probe.pixel_size"), std::string::npos);
  // a pixel wider than the grains resolves no pore (the ROS call that gave porosity 0)
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.pixel_size = 10.0; }).find("larger than the smallest particle radius"),
            std::string::npos);
  EXPECT_NE(with([](pcc::ProbeConfig& c) { c.bulk_relaxation_time = -1; }).find("probe.bulk_relaxation_time"),
            std::string::npos);
  EXPECT_NE(error_of([&] { pcc::measure_porosity(s, {}, 1.5); }).find("reference_porosity"), std::string::npos);
  EXPECT_EQ(error_of([&] { pcc::measure_porosity(s, {}); }), "<no InputError>");

  pcc::Simulation empty(engine_params(probe_config()));
  EXPECT_NE(error_of([&] { pcc::measure_porosity(empty, {}); }).find("particles"), std::string::npos);
  pcc::Simulation flat(engine_params(probe_config()));
  square_packing(flat, 4);
  flat.walls[pcc::kTop].pos = flat.walls[pcc::kBottom].pos;
  EXPECT_NE(error_of([&] { pcc::measure_porosity(flat, {}); }).find("walls"), std::string::npos);
}
