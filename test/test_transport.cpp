// The transport of the aggressive solution (pcc/transport.hpp, issue 28) against its analytic solutions:
// the semi-infinite erfc profile, Danckwerts' profile with first-order consumption, the steady slab with
// consumption, and the exposure integral; the explicit scheme stays bounded at any requested interval.
#include <gtest/gtest.h>

#include <cmath>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/pcc/transport.hpp"

using namespace pcc;

namespace {
TransportParams one_face(double D, double k) {
  TransportParams p;
  p.diffusivity = D;
  p.consumption = k;
  p.faces = {true, false, false, false};  // the bath at x = 0 only: a 1D slab
  return p;
}
/// Largest |c - exact| over the cell centres of row 0.
template <class F>
double max_error(const TransportGrid& g, double L, F exact) {
  double e = 0;
  for (int i = 0; i < g.nx(); ++i) {
    const double x = (i + 0.5) * L / g.nx();
    e = std::max(e, std::fabs(g.c()[static_cast<std::size_t>(i)] - exact(x)));
  }
  return e;
}
}  // namespace

TEST(Transport, PureDiffusionIsTheErfcProfileWithinOnePercent) {
  const double L = 0.04, D = 1e-9, t = 4000;  // 2 sqrt(D t) = 4 mm, a tenth of the slab: semi-infinite
  TransportGrid g(0, 0, L, 0.001, 400, 1, one_face(D, 0));
  g.advance(t);
  const double e = max_error(g, L, [&](double x) { return semi_infinite_concentration(x, t, D, 0); });
  EXPECT_LT(e, 0.01);
  std::printf("erfc: max |c - exact| = %.2e over %d cells\n", e, g.nx());
  EXPECT_NEAR(g.time(), t, 1e-9 * t);
}

TEST(Transport, FirstOrderConsumptionIsDanckwertsWithinOnePercent) {
  const double L = 0.04, D = 1e-9, t = 4000, k = 2.5e-4;  // k t = 1: consumption matters
  TransportGrid g(0, 0, L, 0.001, 400, 1, one_face(D, k));
  g.advance(t);
  const double e = max_error(g, L, [&](double x) { return semi_infinite_concentration(x, t, D, k); });
  EXPECT_LT(e, 0.01);
  std::printf("Danckwerts: max |c - exact| = %.2e\n", e);
  // the profile is below the unconsumed one
  EXPECT_LT(semi_infinite_concentration(0.002, t, D, k), semi_infinite_concentration(0.002, t, D, 0));
}

TEST(Transport, SteadySlabWithConsumptionIsTheCoshProfile) {
  // exposed on both faces of a slab of thickness L: c = cosh(m (x - L/2)) / cosh(m L / 2), m = sqrt(k / D)
  const double L = 0.01, D = 1e-9, k = 4e-5;  // m L = 2
  TransportParams p = one_face(D, k);
  p.faces.right = true;
  TransportGrid g(0, 0, L, 0.001, 200, 1, p);
  g.advance(20.0 / k);  // 20 relaxation times: steady
  const double m = std::sqrt(k / D);
  const double e = max_error(g, L, [&](double x) { return std::cosh(m * (x - L / 2)) / std::cosh(m * L / 2); });
  EXPECT_LT(e, 0.01);
}

TEST(Transport, ExposureIntegratesTheConcentration) {
  // a very fast diffusion fills the box at once: every cell's exposure is the elapsed time
  TransportParams p;
  p.diffusivity = 1e-3;
  TransportGrid g(0, 0, 0.05, 0.1, 10, 20, p);
  g.advance(1.0);
  g.advance(99.0);
  EXPECT_NEAR(g.exposure(0.025, 0.05), 100.0, 0.5);
  EXPECT_NEAR(g.concentration(0.01, 0.09), 1.0, 1e-6);
}

TEST(Transport, AnyIntervalIsStableAndBounded) {
  TransportParams p;
  p.diffusivity = 1e-8;
  p.consumption = 1e-3;
  TransportGrid g(0, 0, 0.05, 0.1, 25, 50, p);
  const int steps = g.advance(1e4);  // many stable_dt()s
  EXPECT_GT(steps, 1);
  for (double c : g.c()) {
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, 1.0);
  }
  // symmetric box, all faces exposed: a symmetric field
  EXPECT_NEAR(g.concentration(0.01, 0.05), g.concentration(0.04, 0.05), 1e-12);
  EXPECT_NEAR(g.concentration(0.025, 0.02), g.concentration(0.025, 0.08), 1e-12);
  EXPECT_THROW(TransportGrid(0, 0, 0.05, 0.1, 0, 5, p), InputError);
  p.diffusivity = -1;
  EXPECT_THROW(TransportGrid(0, 0, 0.05, 0.1, 5, 5, p), InputError);
}
