// pcc_lab core: the peer benchmark case.
#include "pcc_lab/jobs/bench.hpp"

#include <sys/resource.h>

#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>

#include "pcc_lab/engine/simulation.hpp"

namespace pcc {

namespace {
double wall_var(const std::string& text, const std::string& name) {
  std::regex re("variable\\s+" + name + "\\s+equal\\s+([-+0-9.eE]+)");
  std::smatch m;
  if (!std::regex_search(text, m, re)) throw InputError("bench case: walls.in has no variable " + name);
  return std::stod(m[1]);
}
}  // namespace

namespace {

/// The shared peer case (packing.txt: x y r; bonds.txt: i j r0; walls.in: ybot, ytop0, H0).
struct PeerCase {
  std::vector<double> px, py, pr;
  std::vector<std::array<double, 3>> bl;  ///< i, j, r0
  double rmin = 1e30, xlo = 1e300, xhi = -1e300;
  double ybot = 0, ytop = 0, H0 = 0;
};

/// Read the case files strictly: every line is the expected numbers, finite and in range; an error names the
/// file, the line and the field.
PeerCase read_peer_case(const std::string& dir) {
  std::ifstream fp(dir + "/packing.txt"), fb(dir + "/bonds.txt"), fw(dir + "/walls.in");
  if (!fp || !fb || !fw) throw InputError("bench case folder '" + dir + "': needs packing.txt, bonds.txt and walls.in");
  std::stringstream ws;
  ws << fw.rdbuf();
  PeerCase pc;
  pc.ybot = wall_var(ws.str(), "ybot");
  pc.ytop = wall_var(ws.str(), "ytop0");
  pc.H0 = wall_var(ws.str(), "H0");
  auto& px = pc.px;
  auto& py = pc.py;
  auto& pr = pc.pr;
  auto& bl = pc.bl;
  double& rmin = pc.rmin;
  double& xlo = pc.xlo;
  double& xhi = pc.xhi;
  auto fields = [&](const std::string& file, std::istream& in, std::size_t want,
                    const std::function<void(std::size_t, const std::vector<std::string>&)>& row) {
    std::string line;
    std::size_t ln = 0;
    while (std::getline(in, line)) {
      ++ln;
      const auto h = line.find('#');
      if (h != std::string::npos) line.resize(h);
      std::istringstream ls(line);
      std::vector<std::string> f;
      for (std::string t; ls >> t;) f.push_back(t);
      if (f.empty()) continue;
      if (f.size() != want)
        throw InputError("bench case: " + file + " line " + std::to_string(ln) + ": " + std::to_string(want) +
                         " fields expected, got " + std::to_string(f.size()));
      row(ln, f);
    }
  };
  auto number = [&](const std::string& file, std::size_t ln, const char* field, const std::string& t) {
    std::size_t used = 0;
    double v = std::nan("");
    try {
      v = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || !std::isfinite(v))
      throw InputError("bench case: " + file + " line " + std::to_string(ln) + ": " + field + " '" + t +
                       "' is not a finite number");
    return v;
  };
  fields("packing.txt", fp, 3, [&](std::size_t ln, const std::vector<std::string>& f) {
    const double x = number("packing.txt", ln, "x", f[0]), y = number("packing.txt", ln, "y", f[1]);
    const double r = number("packing.txt", ln, "r", f[2]);
    if (!(r > 0)) throw InputError("bench case: packing.txt line " + std::to_string(ln) + ": radius must be > 0");
    px.push_back(x); py.push_back(y); pr.push_back(r);
    rmin = std::min(rmin, r);
    xlo = std::min(xlo, x - r);
    xhi = std::max(xhi, x + r);
  });
  if (px.empty()) throw InputError("bench case: packing.txt holds no particle");
  if (px.size() > 5000000) throw InputError("bench case: packing.txt holds more than 5 000 000 particles");
  std::set<std::pair<long long, long long>> seen;
  fields("bonds.txt", fb, 3, [&](std::size_t ln, const std::vector<std::string>& f) {
    const double da = number("bonds.txt", ln, "i", f[0]), db = number("bonds.txt", ln, "j", f[1]);
    const double r0 = number("bonds.txt", ln, "r0", f[2]);
    const double n = static_cast<double>(px.size());
    if (da != std::floor(da) || db != std::floor(db) || da < 0 || db < 0 || da >= n || db >= n)
      throw InputError("bench case: bonds.txt line " + std::to_string(ln) + ": particle indices must be integers in [0, " +
                       std::to_string(px.size() - 1) + "]");
    if (da == db) throw InputError("bench case: bonds.txt line " + std::to_string(ln) + ": a bond needs two particles");
    if (!(r0 > 0)) throw InputError("bench case: bonds.txt line " + std::to_string(ln) + ": r0 must be > 0");
    const auto key = std::make_pair(static_cast<long long>(std::min(da, db)), static_cast<long long>(std::max(da, db)));
    if (!seen.insert(key).second)
      throw InputError("bench case: bonds.txt line " + std::to_string(ln) + ": duplicate bond " + f[0] + " " + f[1]);
    bl.push_back({da, db, r0});
  });
  if (!(pc.H0 > 0) || !(pc.ytop > pc.ybot)) throw InputError("bench case: walls.in needs ytop0 > ybot and H0 > 0");
  return pc;
}

/// The case's disks and bonds in `sim`, tiled K x K (copy (a, b) shifted by a*Lx, b*H; no bonds across
/// copies), with the peers' contact and bond springs, the platens and the particle order.
void build_peer_sample(Simulation& sim, const PeerCase& pc, int tile, const std::string& order, double kn, double mu) {
  const auto& px = pc.px;
  const auto& py = pc.py;
  const auto& pr = pc.pr;
  const auto& bl = pc.bl;
  const double rmin = pc.rmin, xlo = pc.xlo, xhi = pc.xhi, ybot = pc.ybot, ytop = pc.ytop;
  const double Lx = xhi - xlo, H = ytop - ybot;
  const std::size_t n1 = px.size();
  const double pi = 3.14159265358979323846;
  std::int64_t id = 0;
  for (int ta = 0; ta < tile; ++ta)
    for (int tb = 0; tb < tile; ++tb)
      for (std::size_t k = 0; k < n1; ++k) {
        const double m = pi * pr[k] * pr[k];
        sim.particles.add(px[k] + ta * Lx, py[k] + tb * H, pr[k], m, 0.5 * m * pr[k] * pr[k], id++);
      }
  // Contact stiffness kn = 1e5 for every pair: E* such that 2*min(R)*t*E*/(R1+R2) = kn differs per pair,
  // so the case sets it after the list is built (ContactParams is per pair in the list).
  for (int c = 0; c < tile * tile; ++c)
    for (const auto& e : bl) {
      const int i = static_cast<int>(e[0]) + c * static_cast<int>(n1), j = static_cast<int>(e[1]) + c * static_cast<int>(n1);
      // parallel bond with kbar_n*A = kn (the peers' bond spring), kappa = 1, bending kbar_n*I
      const double rbar = std::min(sim.particles.r[i], sim.particles.r[j]);
      const double area = 2.0 * rbar;
      sim.bonds.add(i, j, rbar, kn / area, kn / area, 1e300, 1e300, 1.0);
    }
  sim.params.rmin = rmin;
  sim.params.friction = mu;
  sim.params.wall_friction = mu;
  sim.params.damping = 0.7;
  // E* chosen so the typical pair (equal radii) gets kn: 2*R*E*/(2R) = E* -> E* = kn; walls 2*t*Ew = kn
  sim.params.contact_modulus = kn;
  sim.params.wall_modulus = 0.5 * kn;
  sim.walls[kBottom].pos = ybot;
  sim.walls[kTop].pos = ybot + tile * H;
  sim.walls[kLeft].active = false;
  sim.walls[kRight].active = false;
  sim.spatial_curve = order == "hilbert" ? SpatialCurve::hilbert : SpatialCurve::rows;
  sim.sort_spatially();
  sim.keep_spatial_order = true;  // as in a test
}

}  // namespace

BenchResult run_peer_bench(const std::string& dir, int threads, std::int64_t steps, int tile,
                           const std::string& backend, const std::string& order) {
  if (order != "rows" && order != "hilbert") throw InputError("bench order must be rows or hilbert, got '" + order + "'");
  if (tile < 1 || tile > 64) throw InputError("bench tile (copies per side) must be in [1, 64], got " + std::to_string(tile));
  const double kn = 1e5, mu = 0.5, dt = 2e-4, erate = 2.5e-3;
  const PeerCase pc = read_peer_case(dir);
  const double ybot = pc.ybot, H0 = pc.H0, H = pc.ytop - pc.ybot;
  Config cfg;
  cfg.sample.thickness = 1.0;
  cfg.sample.density = 1.0;
  cfg.simulation.threads = threads;
  cfg.simulation.backend = backend;
  cfg.simulation.timestep = dt;
  cfg.simulation.check_interval = 1000;
  Simulation sim(engine_params(cfg));
  build_peer_sample(sim, pc, tile, order, kn, mu);
  sim.dt = dt;
  sim.walls[kTop].vel = -erate * H0 * tile;
  sim.set_threads(threads);
  run_cycles(sim, 1);  // the first cycle builds the lists (not timed)
  const auto t0 = std::chrono::steady_clock::now();
  run_cycles(sim, steps - 1);
  const auto t1 = std::chrono::steady_clock::now();
  BenchResult res;
  res.threads = sim.threads();
  res.particles = sim.particles.size();
  res.bonds = sim.bonds.size();
  res.steps = steps;
  res.loop_seconds = std::chrono::duration<double>(t1 - t0).count() * double(steps) / double(std::max<std::int64_t>(1, steps - 1));
  res.ns_per_particle_step = res.loop_seconds * 1e9 / (double(res.particles) * steps);
  res.ns_per_bond_step = res.loop_seconds * 1e9 / (double(res.bonds) * steps);
  res.neighbor_builds = sim.neighbor_builds();
  res.final_axial_strain = (ybot + tile * H - sim.walls[kTop].pos) / (H0 * tile);
  res.tile = tile;
  res.backend = sim.backend();
  res.spatial_sorts = sim.spatial_sorts();
  res.memory = sim.memory_breakdown();
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  res.peak_rss_mb = ru.ru_maxrss / 1024.0;  // Linux: kB
  res.top_wall_force = sim.walls[kTop].force;
  res.intact_bonds = sim.bonds.count_intact();
  return res;
}

nlohmann::ordered_json bench_json(const BenchResult& r, const std::string& order) {
  nlohmann::ordered_json j;
  j["threads"] = r.threads;
  j["particles"] = r.particles;
  j["bonds"] = r.bonds;
  j["steps"] = r.steps;
  j["ns_per_particle_step"] = r.ns_per_particle_step;
  j["ns_per_bond_step"] = r.ns_per_bond_step;
  j["loop_seconds"] = r.loop_seconds;
  j["neighbor_builds"] = r.neighbor_builds;
  j["final_axial_strain"] = r.final_axial_strain;
  j["intact_bonds"] = r.intact_bonds;
  j["tile"] = r.tile;
  j["peak_rss_mb"] = r.peak_rss_mb;
  j["bytes_per_particle"] = r.peak_rss_mb * 1048576.0 / static_cast<double>(r.particles);
  j["top_wall_force"] = r.top_wall_force;  // [N] at the last step (reduced units of the case)
  j["backend"] = r.backend;
  j["order"] = order;
  j["spatial_sorts"] = r.spatial_sorts;
  nlohmann::ordered_json m;  // where the bytes are: engine heap per structure, per particle [B]
  double total = 0;
  for (const auto& kv : r.memory) {
    m[kv.first] = static_cast<double>(kv.second) / static_cast<double>(r.particles);
    total += static_cast<double>(kv.second);
  }
  m["engine_total"] = total / static_cast<double>(r.particles);
  j["bytes_per_particle_by_structure"] = m;
  return j;
}

}  // namespace pcc
