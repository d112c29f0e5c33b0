// pcc_lab core: specimens and boundary conditions of the test types (specimen.hpp).
#include "pcc_lab/lab/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>


namespace pcc {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

TestType test_type(const std::string& name) {
  if (name == "biaxial") return TestType::biaxial;
  if (name == "ucs") return TestType::ucs;
  if (name == "brazilian") return TestType::brazilian;
  if (name == "direct_tension") return TestType::direct_tension;
  throw InputError("config key 'test.type': unknown test type '" + name + "' (biaxial, ucs, brazilian, direct_tension)");
}

std::string test_type_name(TestType t) {
  switch (t) {
    case TestType::biaxial: return "biaxial";
    case TestType::ucs: return "ucs";
    case TestType::brazilian: return "brazilian";
    case TestType::direct_tension: return "direct_tension";
  }
  return "biaxial";
}

std::string specimen_shape(TestType t) { return t == TestType::brazilian ? "disc" : "rectangle"; }

std::size_t carve_disc(Simulation& sim, double diameter, double loading_angle) {
  const double cx = 0.5 * (sim.walls[kLeft].pos + sim.walls[kRight].pos);
  const double cy = 0.5 * (sim.walls[kBottom].pos + sim.walls[kTop].pos);
  const double R = 0.5 * diameter;
  const double flat = R * std::cos(0.5 * loading_angle);  // the flats at |y - cy| = R cos(alpha)
  const auto& P = sim.particles;
  std::vector<char> keep(P.size(), 0);
  std::size_t removed = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    keep[k] = std::hypot(P.x[k] - cx, P.y[k] - cy) + P.r[k] <= R && std::fabs(P.y[k] - cy) + P.r[k] <= flat;
    removed += !keep[k];
  }
  if (removed == P.size()) throw InputError("sample.diameter: no particle lies inside the disc");
  sim.remove_particles(keep);
  // the cut leaves loose grains on the rim (fewer than two intact bonds: they would roll or be squeezed out
  // under a platen instead of carrying load): removed, until every grain is held by two bonds
  for (int pass = 0; pass < 20; ++pass) {
    std::vector<int> nb(sim.particles.size(), 0);
    for (std::size_t k = 0; k < sim.bonds.size(); ++k)
      if (sim.bonds.intact[k]) { ++nb[sim.bonds.i[k]]; ++nb[sim.bonds.j[k]]; }
    std::vector<char> held(sim.particles.size(), 1);
    std::size_t loose = 0;
    for (std::size_t k = 0; k < held.size(); ++k)
      if (nb[k] < 2) { held[k] = 0; ++loose; }
    if (!loose) break;
    if (loose == held.size()) throw InputError("sample.diameter: the carved disc holds no bonded grain");
    sim.remove_particles(held);
    removed += loose;
  }
  for (int w : {kLeft, kRight}) {
    sim.walls[w].active = false;
    sim.walls[w].vel = 0;
    sim.walls[w].force = 0;
  }
  // the platens touch the disc's top and bottom particles
  double top = -std::numeric_limits<double>::infinity(), bottom = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < sim.particles.size(); ++k) {
    top = std::max(top, sim.particles.y[k] + sim.particles.r[k]);
    bottom = std::min(bottom, sim.particles.y[k] - sim.particles.r[k]);
  }
  sim.walls[kTop].pos = top;
  sim.walls[kBottom].pos = bottom;
  sim.invalidate();
  return removed;
}

double brazilian_arc_factor(double loading_angle) {
  const double a = 0.5 * loading_angle;
  return a > 0 ? std::sin(2 * a) / a - 1 : 1.0;
}

std::size_t make_grips(Simulation& sim, double fraction, double speed) {
  const double y0 = sim.walls[kBottom].pos, y1 = sim.walls[kTop].pos;
  const double g = fraction * (y1 - y0);
  auto& P = sim.particles;
  std::size_t n = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const bool top = P.y[k] > y1 - g, bottom = P.y[k] < y0 + g;
    if (!top && !bottom) continue;
    P.m[k] = std::numeric_limits<double>::infinity();
    P.I[k] = std::numeric_limits<double>::infinity();
    P.vx[k] = 0;
    P.vy[k] = top ? speed : -speed;
    P.w[k] = 0;
    ++n;
  }
  for (auto& w : sim.walls) {
    w.active = false;
    w.vel = 0;
    w.force = 0;
  }
  sim.invalidate();  // the inverse masses (0 for the grips) and the wall candidates are rebuilt
  return n;
}

double grip_force(const Simulation& sim) {
  const auto& P = sim.particles;
  const double ymid = 0.5 * (sim.walls[kBottom].pos + sim.walls[kTop].pos);
  double top = 0, bottom = 0;  // the y-resultants on each grip [N]
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (!rigid_particle(sim, k)) continue;
    (P.y[k] > ymid ? top : bottom) += P.fy[k];
  }
  // in tension the sample pulls the top grip down (fy < 0) and the bottom grip up
  return 0.5 * (bottom - top);
}

AveragedStress average_stress(const Simulation& sim, double cx, double cy, double radius) {
  const auto& P = sim.particles;
  std::vector<char> in(P.size(), 0);
  AveragedStress s;
  for (std::size_t k = 0; k < P.size(); ++k) {
    in[k] = std::hypot(P.x[k] - cx, P.y[k] - cy) <= radius;
    s.particles += in[k];
  }
  double sxx = 0, syy = 0, sxy = 0, syx = 0;
  // one link between i and j with force F on j (fn*n + fs*t, link_resultant's convention) and contact point
  // x_i + ri*n = x_j - rj*n: particle i sees -F at +ri*n, particle j sees F at -rj*n; both give
  // -(x_c - x_p) (x) F_p = (ri or rj) * n (x) F
  auto add = [&](int i, int j, double fn, double fs) {
    const double dx = P.x[j] - P.x[i], dy = P.y[j] - P.y[i];
    const double d = std::hypot(dx, dy);
    if (!(d > 0)) return;
    const double nx = dx / d, ny = dy / d;
    const double ov = P.r[i] + P.r[j] - d;
    const double arm = (in[i] ? P.r[i] - 0.5 * ov : 0.0) + (in[j] ? P.r[j] - 0.5 * ov : 0.0);
    if (arm == 0) return;
    const double Fx = fn * nx - fs * ny, Fy = fn * ny + fs * nx;
    sxx += arm * nx * Fx;
    syy += arm * ny * Fy;
    sxy += arm * nx * Fy;
    syx += arm * ny * Fx;
  };
  for (std::size_t k = 0; k < sim.pairs.size(); ++k) {
    const int i = sim.pairs.i[k], j = sim.pairs.j[k];
    if ((in[i] || in[j]) && (sim.pairs.fn[k] != 0 || sim.pairs.fs[k] != 0)) add(i, j, sim.pairs.fn[k], sim.pairs.fs[k]);
  }
  for (std::size_t k = 0; k < sim.bonds.size(); ++k) {
    const int i = sim.bonds.i[k], j = sim.bonds.j[k];
    if (sim.bonds.intact[k] && (in[i] || in[j])) add(i, j, sim.bonds.fn[k], sim.bonds.fs[k]);
  }
  const double V = kPi * radius * radius * sim.params.thickness;  // [m^3]
  s.xx = sxx / V;
  s.yy = syy / V;
  s.xy = 0.5 * (sxy + syx) / V;  // the symmetric part
  return s;
}

}  // namespace pcc
