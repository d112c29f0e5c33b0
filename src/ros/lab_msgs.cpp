// pcc_sim_node: the lab's state as ROS messages (lab_msgs.hpp).
#include "lab_msgs.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <thread>
#include <filesystem>
#include <sstream>

#include "pcc_lab/base/paths.hpp"
#include "pcc_lab/jobs/app.hpp"
#include "record_msg.hpp"

namespace pcc_ros {

pcc::Config node_config(ros::NodeHandle& pnh) {
  std::string path;
  pnh.param<std::string>("config", path, "");
  // '' or 'default' (the launch files' default: a non-empty one, so roslaunch --ros-args does not list it
  // as required): the package's config/default.yaml on this node's host
  const bool builtin = path.empty() || path == "default";
  pcc::Config c = builtin ? pcc::default_config() : pcc::Config::from_file(path);
  // ~overrides: "key=value" assignments, as a list or one string separated by spaces, commas or ';'
  std::vector<std::string> sets;
  if (!pnh.getParam("overrides", sets)) {
    std::string text;
    pnh.param<std::string>("overrides", text, "");
    for (char& ch : text)
      if (ch == '[' || ch == ']' || ch == ',' || ch == ';' || ch == '\'' || ch == '"') ch = ' ';
    std::istringstream is(text);
    for (std::string tok; is >> tok;) sets.push_back(tok);
  }
  for (const auto& s : sets) c.set(s);
  int seed = -1, threads = -1, host_share = 1;
  pnh.param("seed", seed, -1);
  pnh.param("threads", threads, -1);
  pnh.param("host_share", host_share, 1);  // labs sharing this host (lab_pool.launch): "all cores" is divided
  if (seed >= 0) c.seed = seed;
  if (threads >= 0) c.simulation.threads = threads;
  if (c.simulation.threads == 0 && host_share > 1)
    c.simulation.threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / host_share);
  c.output.progress = false;
  c.validate();
  return c;
}

std::vector<std::string> lab_folders(ros::NodeHandle& pnh, std::string& files_dir) {
  std::vector<std::string> dirs;
  // files a service writes stay under ~files_dir; files it reads come from there, ~read_dirs (':'-separated)
  // or the folder of the node's config (material files beside it)
  const char* home = std::getenv("HOME");
  pnh.param<std::string>("files_dir", files_dir, std::string(home ? home : "/tmp") + "/pcc_lab_results");
  if (files_dir.rfind("~/", 0) == 0 && home) files_dir = std::string(home) + files_dir.substr(1);
  dirs = {files_dir};
  std::string extra, cfg_path;
  pnh.param<std::string>("read_dirs", extra, "");
  std::istringstream rd(extra);
  for (std::string d; std::getline(rd, d, ':');)
    if (!d.empty()) dirs.push_back(d);
  pnh.param<std::string>("config", cfg_path, "");
  if (cfg_path == "default") cfg_path.clear();
  for (const auto& c : {cfg_path, pcc::default_config_path()})
    if (!c.empty()) dirs.push_back(std::filesystem::path(c).parent_path().string());
  return dirs;
}

pcc_lab::StressStrain to_msg(const pcc::StressStrainSample& s, std::uint64_t seq, const std::string& frame) {
  pcc_lab::StressStrain m;
  m.header.stamp = stamp();
  m.header.frame_id = frame;
  m.seq_no = seq;
  fill_from_record(s, m);  // every descriptor field, by name (record_msg.hpp)
  return m;
}

pcc_lab::CreepSample to_msg(const pcc::CreepSample& s, std::uint64_t seq, const std::string& frame) {
  pcc_lab::CreepSample m;
  m.header.stamp = stamp();
  m.header.frame_id = frame;
  m.seq_no = seq;
  fill_from_record(s, m);  // every descriptor field, by name (record_msg.hpp)
  return m;
}

pcc_lab::TestSummary summary_msg(const nlohmann::ordered_json& j, const std::string& frame) {
  pcc_lab::TestSummary m;
  m.header.stamp = stamp();
  m.header.frame_id = frame;
  // a number of the JSON (null, e.g. no crack yet: NaN), MPa/GPa keys converted to SI
  auto num = [&](const char* k, double scale = 1.0) {
    const auto it = j.find(k);
    return it != j.end() && it->is_number() ? it->get<double>() * scale : std::numeric_limits<double>::quiet_NaN();
  };
  auto count = [&](const char* k) {
    const auto it = j.find(k);
    return it != j.end() && it->is_number() ? it->get<std::int64_t>() : 0;
  };
  auto str = [&](const char* k) {
    const auto it = j.find(k);
    return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  m.test_id = static_cast<std::uint64_t>(count("test_id"));
  m.seed = count("seed");
  m.particles = static_cast<std::uint32_t>(count("particles"));
  m.bonds = static_cast<std::uint32_t>(count("bonds"));
  m.intact_bonds = static_cast<std::uint32_t>(count("intact_bonds"));
  m.solution = str("solution");
  m.days = num("days");
  m.bond_damage = num("bond_damage");
  m.flaws = static_cast<std::uint32_t>(count("flaws"));
  m.confining_stress = num("confining_stress_mpa", 1e6);
  m.peak_axial_stress = num("peak_axial_stress_mpa", 1e6);
  m.peak_deviatoric_stress = num("peak_deviatoric_stress_mpa", 1e6);
  m.axial_strain_at_peak = num("axial_strain_at_peak");
  m.youngs_modulus = num("youngs_modulus_gpa", 1e9);
  m.poisson_ratio = num("poisson_ratio");
  m.crack_initiation_stress = num("crack_initiation_stress_mpa", 1e6);
  m.residual_stress = num("residual_stress_mpa", 1e6);
  m.n1 = num("n1");
  m.tensile_cracks = static_cast<std::uint32_t>(count("tensile_cracks"));
  m.shear_cracks = static_cast<std::uint32_t>(count("shear_cracks"));
  m.corrosion_cracks = static_cast<std::uint32_t>(count("corrosion_cracks"));
  m.cracks_before_loading = static_cast<std::uint32_t>(count("cracks_before_loading"));
  m.stop_reason = str("stop_reason");
  m.steps = static_cast<std::uint64_t>(count("steps"));
  m.wall_seconds = num("wall_seconds");
  m.test_type = str("test_type");
  m.ucs = num("ucs_mpa", 1e6);
  m.tensile_strength = num("tensile_strength_mpa", 1e6);
  return m;
}

pcc_lab::CrackEvent to_msg(const pcc::CrackEvent& e, std::uint64_t seq, const std::string& frame) {
  pcc_lab::CrackEvent m;
  m.header.stamp = stamp();
  m.header.frame_id = frame;
  m.seq_no = seq;
  fill_from_record(e, m);  // every descriptor field, by name (record_msg.hpp)
  return m;
}

pcc_lab::Porosity to_msg(const pcc::PorosityMeasurement& m, const pcc::LabRecord& r, const std::string& frame) {
  pcc_lab::Porosity o;
  o.header.stamp = stamp();
  o.header.frame_id = frame;
  o.source = "dem";
  o.solution = r.solution;
  o.days = r.days;
  o.porosity = m.porosity;
  o.reference_porosity = m.reference_porosity;
  o.damage = m.damage_vs_reference;
  o.bond_damage = r.bond_damage;
  o.pore_size_edges = m.pore_size_edges;
  o.pore_size_counts = m.pore_size_counts;
  o.t2_edges = m.t2_edges;
  o.t2_amplitude = m.t2_amplitude;
  o.profile_depth_edges = m.profile_depth_edges;
  o.profile_porosity = m.profile_porosity;
  o.profile_damage = m.profile_damage;
  o.map_nx = m.map_nx;
  o.map_ny = m.map_ny;
  o.map_damage.assign(m.map_damage.begin(), m.map_damage.end());
  o.map_porosity.assign(m.map_porosity.begin(), m.map_porosity.end());
  return o;
}

std::string status_phase(pcc::LabPhase p, bool post_peak) { return pcc::phase_name(p, post_peak); }

pcc::Config sample_config(const pcc::Config& base, const pcc_lab::GenerateSample::Request& rq,
                          const std::vector<std::string>& read_dirs) {
  // !(x >= 0): NaN is refused too (it used to fall back to the config's value, issue 30)
  if (!(rq.width >= 0) || !(rq.height >= 0) || !(rq.rmin >= 0) || !(rq.diameter >= 0) || !std::isfinite(rq.width) ||
      !std::isfinite(rq.height) || !std::isfinite(rq.rmin) || !std::isfinite(rq.diameter))
    throw pcc::InputError("width, height, rmin and diameter must be finite and >= 0 (0 keeps the config)");
  pcc::Config c = base;
  if (!rq.material_file.empty()) c.merge_file(pcc::path_inside(read_dirs, rq.material_file, "generate_sample: material_file"));
  c.output.progress = false;
  if (base.simulation.threads) c.simulation.threads = base.simulation.threads;
  if (rq.width > 0) c.sample.width = rq.width;
  if (rq.height > 0) c.sample.height = rq.height;
  if (rq.rmin > 0) c.sample.rmin = rq.rmin;
  if (!rq.shape.empty()) c.sample.shape = rq.shape;  // checked by validate(): rectangle or disc
  if (rq.diameter > 0) c.sample.diameter = rq.diameter;
  if (rq.seed > 0) c.seed = rq.seed;  // SEED_UNSET (0, an empty request) and < 0 keep the node's seed
  return c;
}

pcc::CorrosionConfig corrosion_config(const pcc::CorrosionConfig& base, const pcc_lab::Corrode::Request& rq) {
  if (rq.under_load && !(rq.stress >= 0)) throw pcc::InputError("stress must be >= 0");
  // every number of the request finite, used or not (issue 30: b1 NaN passed for pH3)
  for (const auto& [name, v] : {std::pair<const char*, double>{"b1", rq.b1}, {"b2", rq.b2}, {"c", rq.c}, {"days", rq.days},
                                {"stress", rq.stress}, {"axial_stress", rq.axial_stress}})
    if (!std::isfinite(v)) throw pcc::InputError(std::string(name) + " must be a finite number");
  pcc::CorrosionConfig cc = base;
  cc.solution = rq.solution;
  cc.custom_b1 = rq.b1;
  cc.custom_b2 = rq.b2;
  cc.custom_c = rq.c;
  cc.days = rq.days;
  if (rq.increments > 0) cc.increments = rq.increments;
  cc.confining_stress = rq.under_load ? rq.stress : 0.0;
  if (!rq.model.empty()) cc.model = rq.model;  // checked by Config::validate in Lab::corrode
  if (!rq.exposed_faces.empty()) cc.exposed_faces = rq.exposed_faces;
  if (!(rq.axial_stress >= 0)) throw pcc::InputError("axial_stress must be >= 0");
  cc.axial_stress = rq.axial_stress;
  return cc;
}

namespace {
std::atomic<bool> g_sim_clock{false};
std::atomic<double> g_sim_time{0.0};
}  // namespace

pcc_lab::TestInfo info_msg(const nlohmann::ordered_json& j, const std::string& frame) {
  pcc_lab::TestInfo m;
  m.header.stamp = stamp();
  m.header.frame_id = frame;
  m.test_id = j.value("test_id", 0u);
  m.program = j.value("program", std::string());
  m.version = j.value("version", std::string());
  m.seed = j.value("seed", static_cast<std::int64_t>(0));
  m.solution = j.value("solution", std::string());
  m.days = j.value("days", 0.0);
  m.bond_damage = j.value("bond_damage", 0.0);
  m.confining_stress = j.value("confining_stress", 0.0);
  m.test_type = j.value("test_type", std::string());
  m.shape = j.value("shape", std::string());
  m.particles = j.value("particles", 0u);
  m.bonds = j.value("bonds", 0u);
  m.flaws = j.value("flaws", 0u);
  m.config_yaml = j.value("config", std::string());
  return m;
}

void use_sim_clock(bool on) { g_sim_clock = on; }
bool sim_clock() { return g_sim_clock; }
void set_sim_time(double seconds) {
  if (std::isfinite(seconds) && seconds >= 0) g_sim_time = seconds;
}
ros::Time stamp() {
  if (!g_sim_clock) return ros::Time::now();
  return ros::Time(std::min(g_sim_time.load(), 4.0e9));  // ros::Time holds 32-bit seconds
}

pcc_lab::CrackCounts crack_counts(const pcc::Simulation& sim, std::size_t first_test_crack, const std::string& frame) {
  pcc_lab::CrackCounts c;
  c.header.stamp = stamp();
  c.header.frame_id = frame;
  for (std::size_t k = 0; k < sim.cracks.size(); ++k) {
    const auto& e = sim.cracks[k];
    if (e.cause == pcc::CrackCause::corrosion) ++c.corrosion;
    else if (k >= first_test_crack && e.mode == pcc::CrackMode::tensile) ++c.tensile;
    else if (k >= first_test_crack && e.mode == pcc::CrackMode::shear) ++c.shear;
  }
  c.total = sim.cracks.size();
  c.bonds = sim.bonds.size();
  c.intact_bonds = sim.bonds.count_intact();
  return c;
}

namespace {

visualization_msgs::Marker marker(const std::string& frame, const ros::Time& stamp, const std::string& ns, int id, int type) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  return m;
}

/// The colour field of each particle, in [0, fmax]: displacement from the reference (by stable id), or the
/// mean |Fn|/A of its bonds (stress), or the broken fraction of its bonds (damage, fmax = 1).
std::vector<double> particle_field(const pcc::Simulation& sim, const PositionsById& ref, const std::string& color_field,
                                   double& fmax) {
  const auto& P = sim.particles;
  std::vector<double> field(P.size(), 0.0);
  fmax = 1e-30;
  if (color_field == "displacement") {
    for (std::size_t k = 0; k < P.size(); ++k) {
      const auto it = ref.find(P.id[k]);
      if (it != ref.end()) field[k] = std::hypot(P.x[k] - it->second[0], P.y[k] - it->second[1]);
      fmax = std::max(fmax, field[k]);
    }
    return field;
  }
  std::vector<double> sum(P.size(), 0.0), cnt(P.size(), 0.0);
  for (std::size_t b = 0; b < sim.bonds.size(); ++b) {
    double v = color_field == "stress" ? (sim.bonds.intact[b] ? std::fabs(sim.bonds.fn[b]) / sim.bonds.area[b] : 0.0)
                                        : (sim.bonds.intact[b] ? sim.bonds.damage[b] : 1.0);
    for (int e : {sim.bonds.i[b], sim.bonds.j[b]}) { sum[e] += v; cnt[e] += 1; }
  }
  for (std::size_t k = 0; k < P.size(); ++k) {
    field[k] = cnt[k] > 0 ? sum[k] / cnt[k] : 0.0;
    fmax = std::max(fmax, field[k]);
  }
  if (color_field == "damage") fmax = 1.0;
  return field;
}

/// Particles: SPHERE_LIST markers share one scale, so radii go in 4 bins (one marker each).
void particle_markers(const pcc::Simulation& sim, const std::vector<double>& field, double fmax, double rmin, double rmax,
                      const std::string& frame, const ros::Time& stamp, visualization_msgs::MarkerArray& arr) {
  const auto& P = sim.particles;
  const int bins = 4;
  for (int b = 0; b < bins; ++b) {
    auto m = marker(frame, stamp, "particles", b, visualization_msgs::Marker::SPHERE_LIST);
    const double lo = rmin + (rmax - rmin) * b / bins, hi = rmin + (rmax - rmin) * (b + 1) / bins;
    const double d = 2 * 0.5 * (lo + hi);
    m.scale.x = m.scale.y = m.scale.z = d;
    for (std::size_t k = 0; k < P.size(); ++k) {
      const int bk = rmax > rmin ? std::min(bins - 1, static_cast<int>((P.r[k] - rmin) / (rmax - rmin) * bins)) : 0;
      if (bk != b) continue;
      geometry_msgs::Point p;
      p.x = P.x[k];
      p.y = P.y[k];
      m.points.push_back(p);
      std_msgs::ColorRGBA c;
      const double f = std::min(1.0, field[k] / fmax);
      c.r = 0.55 + 0.45 * f;
      c.g = 0.55 + 0.1 * f;
      c.b = 0.6 - 0.5 * f;
      c.a = 1.0;
      m.colors.push_back(c);
    }
    arr.markers.push_back(m);
  }
}

/// Bonds coloured by damage (green intact -> orange corroded), at height z.
visualization_msgs::Marker bond_marker(const pcc::Simulation& sim, double width, double z, const std::string& frame,
                                       const ros::Time& stamp) {
  const auto& P = sim.particles;
  auto m = marker(frame, stamp, "bonds", 0, visualization_msgs::Marker::LINE_LIST);
  m.scale.x = width;
  for (std::size_t b = 0; b < sim.bonds.size(); ++b) {
    if (!sim.bonds.intact[b]) continue;
    geometry_msgs::Point p, q;
    p.x = P.x[sim.bonds.i[b]]; p.y = P.y[sim.bonds.i[b]]; p.z = z;
    q.x = P.x[sim.bonds.j[b]]; q.y = P.y[sim.bonds.j[b]]; q.z = z;
    std_msgs::ColorRGBA c;
    const double D = sim.bonds.damage[b];
    c.r = 0.2 + 0.8 * D; c.g = 0.7 - 0.3 * D; c.b = 0.2; c.a = 0.6;
    m.points.push_back(p); m.points.push_back(q);
    m.colors.push_back(c); m.colors.push_back(c);
  }
  return m;
}

/// Cracks: tensile red, shear black (as in the paper's figures), at height z.
visualization_msgs::Marker crack_marker(const pcc::Simulation& sim, double width, double z, const std::string& frame,
                                        const ros::Time& stamp) {
  auto m = marker(frame, stamp, "cracks", 0, visualization_msgs::Marker::LINE_LIST);
  m.scale.x = width;
  for (const auto& e : sim.cracks) {
    geometry_msgs::Point p, q;
    const double dx = 0.5 * e.size * std::cos(e.orientation), dy = 0.5 * e.size * std::sin(e.orientation);
    p.x = e.x - dx; p.y = e.y - dy; p.z = z;
    q.x = e.x + dx; q.y = e.y + dy; q.z = z;
    std_msgs::ColorRGBA c;
    c.a = 1.0;
    if (e.mode == pcc::CrackMode::tensile) c.r = 1.0;
    m.points.push_back(p); m.points.push_back(q);
    m.colors.push_back(c); m.colors.push_back(c);
  }
  if (m.points.empty()) m.action = visualization_msgs::Marker::DELETE;
  return m;
}

/// The wall box and the flaws (blue, at height z).
void wall_and_flaw_markers(const pcc::Simulation& sim, const std::vector<pcc::Flaw>& flaws, double rmin, double z,
                           const std::string& frame, const ros::Time& stamp, visualization_msgs::MarkerArray& arr) {
  auto m = marker(frame, stamp, "walls", 0, visualization_msgs::Marker::LINE_LIST);
  m.scale.x = 0.5 * rmin;
  m.color.r = m.color.g = m.color.b = 0.2;
  m.color.a = 1.0;
  // the walls in use (a Brazilian disc has no side walls, a direct tension test none: its grips are the
  // end layers of particles), each a segment across the box
  const double x0 = sim.walls[pcc::kLeft].pos, x1 = sim.walls[pcc::kRight].pos;
  const double y0 = sim.walls[pcc::kBottom].pos, y1 = sim.walls[pcc::kTop].pos;
  auto segment = [&](double ax, double ay, double bx, double by) {
    geometry_msgs::Point p, q;
    p.x = ax; p.y = ay; q.x = bx; q.y = by;
    m.points.push_back(p);
    m.points.push_back(q);
  };
  if (sim.walls[pcc::kBottom].active) segment(x0, y0, x1, y0);
  if (sim.walls[pcc::kTop].active) segment(x0, y1, x1, y1);
  if (sim.walls[pcc::kLeft].active) segment(x0, y0, x0, y1);
  if (sim.walls[pcc::kRight].active) segment(x1, y0, x1, y1);
  if (m.points.empty()) m.action = visualization_msgs::Marker::DELETE;
  arr.markers.push_back(m);
  auto f = marker(frame, stamp, "flaws", 0, visualization_msgs::Marker::LINE_LIST);
  f.scale.x = 0.6 * rmin;
  f.color.b = 1.0;
  f.color.a = 1.0;
  for (const auto& fl : flaws) {
    geometry_msgs::Point p, q;
    fl.endpoints(p.x, p.y, q.x, q.y);
    p.z = q.z = z;
    f.points.push_back(p);
    f.points.push_back(q);
  }
  if (f.points.empty()) f.action = visualization_msgs::Marker::DELETE;
  arr.markers.push_back(f);
}

}  // namespace

visualization_msgs::MarkerArray lab_markers(const pcc::Simulation& sim, const std::vector<pcc::Flaw>& flaws,
                                            const PositionsById& ref,
                                            const std::string& color_field, const std::string& frame, const ros::Time& stamp) {
  visualization_msgs::MarkerArray arr;
  double rmin = 1e30, rmax = 0;
  for (double R : sim.particles.r) { rmin = std::min(rmin, R); rmax = std::max(rmax, R); }
  const double zb = 1.1 * rmax, zc = 1.2 * rmax, zf = 1.3 * rmax;  // above the spheres' tops
  double fmax = 0;
  const auto field = particle_field(sim, ref, color_field, fmax);
  particle_markers(sim, field, fmax, rmin, rmax, frame, stamp, arr);
  arr.markers.push_back(bond_marker(sim, 0.3 * rmin, zb, frame, stamp));
  arr.markers.push_back(crack_marker(sim, 0.4 * rmin, zc, frame, stamp));
  wall_and_flaw_markers(sim, flaws, rmin, zf, frame, stamp, arr);
  return arr;
}

}  // namespace pcc_ros
