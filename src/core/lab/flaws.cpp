// pcc_lab core: pre-existing flaws.
#include "pcc_lab/lab/flaws.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace pcc {

namespace {
constexpr double kPi = 3.14159265358979323846;

double seg_seg_distance(const Flaw& a, const Flaw& b) {
  double ax0, ay0, ax1, ay1, bx0, by0, bx1, by1;
  a.endpoints(ax0, ay0, ax1, ay1);
  b.endpoints(bx0, by0, bx1, by1);
  // proper intersection test, else the smallest endpoint-to-segment distance
  auto cross = [](double ux, double uy, double vx, double vy) { return ux * vy - uy * vx; };
  const double d1 = cross(ax1 - ax0, ay1 - ay0, bx0 - ax0, by0 - ay0);
  const double d2 = cross(ax1 - ax0, ay1 - ay0, bx1 - ax0, by1 - ay0);
  const double d3 = cross(bx1 - bx0, by1 - by0, ax0 - bx0, ay0 - by0);
  const double d4 = cross(bx1 - bx0, by1 - by0, ax1 - bx0, ay1 - by0);
  if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0))) return 0.0;
  return std::min(std::min(a.distance(bx0, by0), a.distance(bx1, by1)), std::min(b.distance(ax0, ay0), b.distance(ax1, ay1)));
}
}  // namespace

Flaw Flaw::from_segment(double x0, double y0, double x1, double y1, double aperture) {
  Flaw f;
  f.cx = 0.5 * (x0 + x1);
  f.cy = 0.5 * (y0 + y1);
  f.length = std::hypot(x1 - x0, y1 - y0);
  f.angle = std::atan2(y1 - y0, x1 - x0);
  f.aperture = aperture;
  return f;
}

void Flaw::endpoints(double& x0, double& y0, double& x1, double& y1) const {
  const double dx = 0.5 * length * std::cos(angle), dy = 0.5 * length * std::sin(angle);
  x0 = cx - dx; y0 = cy - dy; x1 = cx + dx; y1 = cy + dy;
}

double Flaw::distance(double x, double y) const {
  double x0, y0, x1, y1;
  endpoints(x0, y0, x1, y1);
  const double vx = x1 - x0, vy = y1 - y0, L2 = vx * vx + vy * vy;
  double t = L2 > 0 ? ((x - x0) * vx + (y - y0) * vy) / L2 : 0.0;
  t = std::max(0.0, std::min(1.0, t));
  return std::hypot(x - (x0 + t * vx), y - (y0 + t * vy));
}

std::vector<Flaw> echelon_layout(const Simulation& sim, const FlawLayoutParams& p) {
  if (p.count < 1) throw InputError("flaw layout: count must be >= 1");
  if (!(p.length > 0)) throw InputError("flaw layout: length must be > 0");
  if (!(p.bridge >= 0)) throw InputError("flaw layout: bridge must be >= 0");
  // flaw k spans [s_k, s_k + L] along u = (cos alpha, sin alpha), offset by k*(L*u + B*b) where
  // b = (cos beta, sin beta): the inner tip (end) of flaw k and the start of flaw k+1 are B apart along b
  const double ux = std::cos(p.alpha), uy = std::sin(p.alpha), bx = std::cos(p.beta), by = std::sin(p.beta);
  std::vector<Flaw> out;
  double sx = 0, sy = 0;
  std::vector<std::pair<double, double>> starts;
  for (int k = 0; k < p.count; ++k) {
    starts.push_back({sx, sy});
    sx += p.length * ux + p.bridge * bx;
    sy += p.length * uy + p.bridge * by;
  }
  // centre the whole layout in the sample
  double mx = 0, my = 0;
  for (auto& s : starts) { mx += s.first + 0.5 * p.length * ux; my += s.second + 0.5 * p.length * uy; }
  mx /= p.count;
  my /= p.count;
  const double cx = 0.5 * (sim.walls[kLeft].pos + sim.walls[kRight].pos);
  const double cy = 0.5 * (sim.walls[kBottom].pos + sim.walls[kTop].pos);
  const double ap = p.aperture > 0 ? p.aperture : sim.params.rmin;
  for (auto& s : starts) {
    Flaw f;
    f.cx = s.first + 0.5 * p.length * ux - mx + cx;
    f.cy = s.second + 0.5 * p.length * uy - my + cy;
    f.length = p.length;
    f.angle = p.alpha;
    f.aperture = ap;
    out.push_back(f);
  }
  return out;
}

std::vector<Flaw> flaw_layout(const std::string& name, const Simulation& sim) {
  return echelon_layout(sim, parse_flaw_layout(name));
}

FlawLayoutParams parse_flaw_layout(const std::string& name) {
  FlawLayoutParams p;
  std::string rest;
  if (name.rfind("two_flaw_beta", 0) == 0) { p.count = 2; rest = name.substr(13); }
  else if (name.rfind("three_flaw_beta", 0) == 0) { p.count = 3; rest = name.substr(15); }
  else throw InputError("unknown flaw layout '" + name + "' (two_flaw_beta<deg>, three_flaw_beta<deg>)");
  // plain decimal degrees only (strtod alone would read "0x2d" as 45 and "1e1" as 10)
  const bool decimal = !rest.empty() && rest.find_first_not_of("0123456789.") == std::string::npos &&
                       std::count(rest.begin(), rest.end(), '.') <= 1 && rest.front() != '.' && rest.back() != '.';
  char* end = nullptr;
  const double deg = decimal ? std::strtod(rest.c_str(), &end) : 0.0;
  if (!decimal || *end != '\0' || !(deg > 0 && deg < 180))
    throw InputError("flaw layout '" + name + "': the bridge angle must be a number of degrees in (0, 180)");
  p.beta = deg * kPi / 180.0;
  return p;
}

std::size_t create_flaws(Simulation& sim, const std::vector<Flaw>& flaws, const std::vector<Flaw>& existing) {
  const double x0 = sim.walls[kLeft].pos, x1 = sim.walls[kRight].pos;
  const double y0 = sim.walls[kBottom].pos, y1 = sim.walls[kTop].pos;
  for (std::size_t k = 0; k < flaws.size(); ++k) {
    const Flaw& f = flaws[k];
    if (!(f.length > 0)) throw InputError("flaw " + std::to_string(k) + ": length must be > 0");
    if (!(f.aperture >= 0)) throw InputError("flaw " + std::to_string(k) + ": aperture must be >= 0");
    double a, b, c, d;
    f.endpoints(a, b, c, d);
    const double m = 0.5 * f.aperture;
    if (std::min(a, c) - m < x0 || std::max(a, c) + m > x1 || std::min(b, d) - m < y0 || std::max(b, d) + m > y1) {
      std::ostringstream os;
      os << "flaw " << k << " (" << a << ", " << b << ") - (" << c << ", " << d << ") m leaves the sample [" << x0 << ", "
         << x1 << "] x [" << y0 << ", " << y1 << "]";
      throw InputError(os.str());
    }
    for (std::size_t j = 0; j < k; ++j)
      if (seg_seg_distance(f, flaws[j]) <= 0.5 * (f.aperture + flaws[j].aperture))
        throw InputError("flaw " + std::to_string(k) + " overlaps flaw " + std::to_string(j));
    for (std::size_t j = 0; j < existing.size(); ++j)
      if (seg_seg_distance(f, existing[j]) <= 0.5 * (f.aperture + existing[j].aperture))
        throw InputError("flaw " + std::to_string(k) + " overlaps flaw " + std::to_string(j) +
                         " already cut in this sample");
  }
  const auto& P = sim.particles;
  std::vector<char> keep(P.size(), 1);
  std::size_t removed = 0;
  for (std::size_t q = 0; q < P.size(); ++q)
    for (const Flaw& f : flaws)
      if (f.distance(P.x[q], P.y[q]) < P.r[q] + 0.5 * f.aperture) {
        keep[q] = 0;
        ++removed;
        break;
      }
  if (removed) sim.remove_particles(keep);
  return removed;
}

}  // namespace pcc
