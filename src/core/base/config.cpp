// pcc_lab core: configuration registry, YAML loading, overrides and validation.
#include "pcc_lab/base/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

namespace pcc {
namespace {

struct Entry {
  ConfigKeyInfo info;
  std::function<void(Config&, const std::string&)> set;
  std::function<std::string(const Config&)> get;
};

std::string fmt_double(double v) {
  // shortest text that reads back to the same double; exponents get a mantissa dot ("5.0e+06") so that
  // YAML 1.1 readers (PyYAML) also see a number
  for (int prec = 6; prec <= 17; ++prec) {
    std::ostringstream os;
    os << std::setprecision(prec) << v;
    std::string t = os.str();
    if (std::stod(t) != v) continue;
    auto e = t.find('e');
    if (e != std::string::npos && t.find('.') == std::string::npos) t.insert(e, ".0");
    return t;
  }
  return std::to_string(v);
}
std::string to_text(double v) { return fmt_double(v); }
std::string to_text(int v) { return std::to_string(v); }
std::string to_text(std::int64_t v) { return std::to_string(v); }
std::string to_text(bool v) { return v ? "true" : "false"; }
std::string to_text(const std::string& v) { return v; }

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r\n");
  auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

void parse(const std::string& key, const std::string& raw, double& out) {
  std::string s = trim(raw);
  try {
    size_t pos = 0;
    out = std::stod(s, &pos);
    if (pos != s.size()) throw std::invalid_argument(s);
  } catch (const std::exception&) {
    throw InputError("config key '" + key + "': expected a number, got '" + s + "'");
  }
  if (!std::isfinite(out)) throw InputError("config key '" + key + "': value must be finite");
}
void parse(const std::string& key, const std::string& raw, std::int64_t& out) {
  std::string s = trim(raw);
  try {
    size_t pos = 0;
    out = std::stoll(s, &pos);
    if (pos != s.size()) throw std::invalid_argument(s);
  } catch (const std::exception&) {
    throw InputError("config key '" + key + "': expected an integer, got '" + s + "'");
  }
}
void parse(const std::string& key, const std::string& raw, int& out) {
  std::int64_t v;
  parse(key, raw, v);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw InputError("config key '" + key + "': integer out of range");
  out = static_cast<int>(v);
}
void parse(const std::string& key, const std::string& raw, std::string& out) {
  out = trim(raw);
  if (out.empty()) throw InputError("config key '" + key + "': empty value");
}
void parse(const std::string& key, const std::string& raw, bool& out) {
  std::string s = trim(raw);
  if (s == "true" || s == "True" || s == "1" || s == "yes") out = true;
  else if (s == "false" || s == "False" || s == "0" || s == "no") out = false;
  else throw InputError("config key '" + key + "': expected true or false, got '" + s + "'");
}

template <class T, class Acc>
Entry make_entry(const std::string& key, const char* type, const char* unit, const char* doc, Acc acc) {
  Entry e;
  Config defaults;
  e.info = {key, type, unit, doc, to_text(acc(defaults))};
  e.set = [key, acc](Config& c, const std::string& v) { parse(key, v, acc(c)); };
  e.get = [acc](const Config& c) { return to_text(acc(const_cast<Config&>(c))); };
  return e;
}

const std::vector<Entry>& registry() {
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> v;
    v.push_back(make_entry<std::int64_t>("seed", "int", "-", "random seed (sample, bond strengths; >= 0)",
                                         [](Config& c) -> std::int64_t& { return c.seed; }));
#define PCC_REG(section, type, name, def, unit, doc)                                        \
  v.push_back(make_entry<type>(#section "." #name, #type, unit, doc,                         \
                               [](Config& c) -> type& { return c.section.name; }));
#define PCC_REG_SAMPLE(type, name, def, unit, doc) PCC_REG(sample, type, name, def, unit, doc)
#define PCC_REG_MATERIAL(type, name, def, unit, doc) PCC_REG(material, type, name, def, unit, doc)
#define PCC_REG_GENESIS(type, name, def, unit, doc) PCC_REG(genesis, type, name, def, unit, doc)
#define PCC_REG_SIMULATION(type, name, def, unit, doc) PCC_REG(simulation, type, name, def, unit, doc)
#define PCC_REG_TEST(type, name, def, unit, doc) PCC_REG(test, type, name, def, unit, doc)
#define PCC_REG_CORROSION(type, name, def, unit, doc) PCC_REG(corrosion, type, name, def, unit, doc)
#define PCC_REG_CREEP(type, name, def, unit, doc) PCC_REG(creep, type, name, def, unit, doc)
#define PCC_REG_PROBE(type, name, def, unit, doc) PCC_REG(probe, type, name, def, unit, doc)
#define PCC_REG_OUTPUT(type, name, def, unit, doc) PCC_REG(output, type, name, def, unit, doc)
    PCC_SAMPLE_KEYS(PCC_REG_SAMPLE)
    PCC_MATERIAL_KEYS(PCC_REG_MATERIAL)
    PCC_GENESIS_KEYS(PCC_REG_GENESIS)
    PCC_SIMULATION_KEYS(PCC_REG_SIMULATION)
    PCC_TEST_KEYS(PCC_REG_TEST)
    PCC_CORROSION_KEYS(PCC_REG_CORROSION)
    PCC_CREEP_KEYS(PCC_REG_CREEP)
    PCC_PROBE_KEYS(PCC_REG_PROBE)
    PCC_OUTPUT_KEYS(PCC_REG_OUTPUT)
    return v;
  }();
  return entries;
}

// Keys renamed since earlier releases: old configs still load (same meaning, new name).
const std::map<std::string, std::string>& renamed_keys() {
  static const std::map<std::string, std::string> m{{"test.stop_peak_fraction", "test.stop_at_fraction_of_peak"}};
  return m;
}

const Entry& find(const std::string& key_in) {
  auto r = renamed_keys().find(key_in);
  const std::string& key = r == renamed_keys().end() ? key_in : r->second;
  for (const auto& e : registry())
    if (e.info.key == key) return e;
  throw InputError("unknown config key '" + key + "'");
}

void walk(Config& c, const YAML::Node& node, const std::string& prefix) {
  if (node.IsMap()) {
    std::set<std::string> seen;  // YAML keeps the last of two equal keys: here a key given twice is an error
    for (const auto& kv : node) {
      std::string k = kv.first.as<std::string>();
      const std::string full = prefix.empty() ? k : prefix + "." + k;
      if (!seen.insert(k).second) throw InputError("config key '" + full + "' is given twice");
      walk(c, kv.second, full);
    }
  } else if (node.IsScalar()) {
    find(prefix).set(c, node.Scalar());
  } else if (node.IsNull()) {
    if (!prefix.empty()) throw InputError("config key '" + prefix + "': missing value");
  } else {
    throw InputError("config key '" + prefix + "': expected a scalar value");
  }
}

}  // namespace

const std::vector<ConfigKeyInfo>& config_keys() {
  static const std::vector<ConfigKeyInfo> keys = [] {
    std::vector<ConfigKeyInfo> k;
    for (const auto& e : registry()) k.push_back(e.info);
    return k;
  }();
  return keys;
}

Config Config::from_yaml_string(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& ex) {
    throw InputError("malformed YAML in " + origin + ": " + ex.what());
  }
  Config c;
  if (!root.IsNull() && !root.IsMap())
    throw InputError("malformed config " + origin + ": top level must be a mapping of sections");
  walk(c, root, "");
  return c;
}

Config Config::from_file(const std::string& path) {
  Config c;
  c.merge_file(path);
  return c;
}

void Config::merge_file(const std::string& path) {
  {  // a FIFO or device would block or never end (issue 30)
    std::error_code ec;
    const auto st = std::filesystem::status(path, ec);
    if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
      throw InputError("config file '" + path + "' is not a regular file (a FIFO, device or directory)");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError("cannot read config file '" + path + "'");
  } catch (const YAML::Exception& ex) {
    throw InputError("malformed YAML in '" + path + "': " + ex.what());
  }
  if (!root.IsNull() && !root.IsMap())
    throw InputError("malformed config '" + path + "': top level must be a mapping of sections");
  Config c = *this;
  walk(c, root, "");
  *this = c;
}

void Config::set(const std::string& key, const std::string& value) { find(trim(key)).set(*this, value); }

void Config::set(const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("a config override expects key=value, got '" + assignment + "'");
  set(assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::string Config::get(const std::string& key) const { return find(key).get(*this); }

std::string Config::to_yaml() const {
  std::ostringstream os;
  std::string section;
  for (const auto& e : registry()) {
    const auto& k = e.info.key;
    auto dot = k.find('.');
    if (dot == std::string::npos) {
      os << k << ": " << e.get(*this) << "\n";
      continue;
    }
    std::string s = k.substr(0, dot);
    if (s != section) {
      os << s << ":\n";
      section = s;
    }
    os << "  " << k.substr(dot + 1) << ": " << e.get(*this) << "\n";
  }
  return os.str();
}

std::string Config::to_commented_yaml() const {
  std::ostringstream os;
  std::string section;
  for (const auto& e : registry()) {
    const auto& k = e.info.key;
    auto dot = k.find('.');
    std::string name = dot == std::string::npos ? k : k.substr(dot + 1);
    std::string s = dot == std::string::npos ? "" : k.substr(0, dot);
    if (s != section) {
      os << "\n" << s << ":\n";
      section = s;
    }
    std::string indent = s.empty() ? "" : "  ";
    std::string line = indent + name + ": " + e.get(*this);
    if (line.size() < 34) line.append(34 - line.size(), ' ');
    os << line << " # [" << e.info.unit << "] " << e.info.doc << " (default " << e.info.default_value << ")\n";
  }
  return os.str();
}

double strain_per_wave_transit(const Config& cfg, double strain_rate) {
  const double c = std::sqrt(cfg.material.contact_modulus / cfg.sample.density);  // [m/s]
  const double s = strain_rate * cfg.sample.height / c;
  return std::isfinite(s) ? s : std::numeric_limits<double>::infinity();
}

std::string quasi_static_message(const Config& cfg, double strain_rate, double bound, const std::string& key) {
  const double c = std::sqrt(cfg.material.contact_modulus / cfg.sample.density);
  std::ostringstream os;
  os << "'" << key << "' = " << strain_rate << " /s applies " << strain_per_wave_transit(cfg, strain_rate)
     << " axial strain while an elastic wave crosses the sample once (rate * sample.height / c, wave speed c = "
     << c << " m/s = sqrt(material.contact_modulus/sample.density)): not quasi-static above " << bound
     << ", i.e. above " << bound * c / cfg.sample.height << " /s for this sample";
  return os.str();
}

Config specimen_box(const Config& cfg) {
  Config c = cfg;
  if (c.sample.shape == "disc") c.sample.width = c.sample.height = c.sample.diameter;
  return c;
}

std::size_t estimated_particles(const Config& cfg_in) {
  const Config cfg = specimen_box(cfg_in);
  const double a = cfg.sample.rmin, b = cfg.sample.rmin * cfg.sample.radius_ratio;
  const double mean_area = 3.14159265358979323846 * (a * a + a * b + b * b) / 3.0;  // pi*E[R^2], R uniform
  const double n = (1.0 - cfg.genesis.target_porosity) * cfg.sample.width * cfg.sample.height / mean_area;
  return n > 0 && std::isfinite(n) ? static_cast<std::size_t>(std::llround(std::min(n, 1e18))) : 0;
}

double estimated_memory(const Config& cfg) { return 1200.0 * static_cast<double>(estimated_particles(cfg)); }

namespace {
void check_positive(const char* key, double v) {
  if (!(v > 0)) throw InputError("config key '" + std::string(key) + "' must be > 0 (got " + fmt_double(v) + ")");
}
void check_nonneg(const char* key, double v) {
  if (!(v >= 0)) throw InputError("config key '" + std::string(key) + "' must be >= 0 (got " + fmt_double(v) + ")");
}
void check_in_range(const char* key, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw InputError("config key '" + std::string(key) + "' must be in [" + fmt_double(lo) + ", " + fmt_double(hi) +
                     "] (got " + fmt_double(v) + ")");
}

/// The genesis keys (docs/model.md section 2): the absolute overrides >= 0 (0: the relative recipe), the
/// relative factors in their documented ranges.
// the specimen and the test type (test types: docs/model.md "Test types")
void validate_specimen(const SampleConfig& sample, const TestConfig& test) {
  if (sample.shape != "rectangle" && sample.shape != "disc")
    throw InputError("config key 'sample.shape' must be rectangle or disc (got '" + sample.shape + "')");
  if (!(sample.diameter > 0) || sample.rmin * sample.radius_ratio * 8 > sample.diameter)
    throw InputError("config key 'sample.diameter' must be > 0 and at least 8 largest radii (8 x sample.rmin x sample.radius_ratio), got " +
                     fmt_double(sample.diameter));
  if (!(sample.loading_angle >= 0 && sample.loading_angle <= 1.0))
    throw InputError("config key 'sample.loading_angle' must be in [0, 1] rad (about 57 deg; default 0.349, 20 deg), got " +
                     fmt_double(sample.loading_angle));
  const auto& t = test.type;
  if (t != "biaxial" && t != "ucs" && t != "brazilian" && t != "direct_tension")
    throw InputError("config key 'test.type': unknown test type '" + t + "' (biaxial, ucs, brazilian, direct_tension)");
  if (!(test.grip_fraction > 0 && test.grip_fraction <= 0.3))
    throw InputError("config key 'test.grip_fraction' must be in (0, 0.3] (each grip is that fraction of the height), got " +
                     fmt_double(test.grip_fraction));
}

// the time processes: the corrosion front, corrosion under load, stress-corrosion creep (docs/model.md
// "Corrosion front", "Stress corrosion")
void validate_time_processes(const Config& c) {
  const auto& k = c.corrosion;
  if (k.model != "uniform" && k.model != "front")
    throw InputError("config key 'corrosion.model' must be uniform or front (got '" + k.model + "')");
  if (k.exposed_faces != "all" && k.exposed_faces != "lateral" && k.exposed_faces != "top_bottom")
    throw InputError("config key 'corrosion.exposed_faces' must be all, lateral or top_bottom (got '" + k.exposed_faces + "')");
  check_in_range("corrosion.front_diffusivity", k.front_diffusivity, 0, 1e-6);
  check_in_range("corrosion.front_cell_size", k.front_cell_size, 1e-4, 0.05);
  check_in_range("corrosion.front_reference_width", k.front_reference_width, 1e-3, 1.0);
  check_in_range("corrosion.front_reference_height", k.front_reference_height, 1e-3, 1.0);
  if (k.front_reference_width / k.front_cell_size > 400 || k.front_reference_height / k.front_cell_size > 400)
    throw InputError("config key 'corrosion.front_cell_size': at most 400 cells across the reference sample (got " +
                     fmt_double(k.front_cell_size) + " m)");
  if (k.model == "front" && c.sample.shape != "rectangle")
    throw InputError("config key 'corrosion.model': front needs sample.shape rectangle (the transport grid covers the wall box)");
  check_in_range("corrosion.axial_stress", k.axial_stress, 0, 1e9);
  check_in_range("corrosion.axial_stress_ratio", k.axial_stress_ratio, 0, 0.99);
  check_in_range("corrosion.confining_stress", k.confining_stress, 0, 1e9);
  const auto& r = c.creep;
  check_in_range("creep.stress_ratio", r.stress_ratio, 0.05, 0.99);
  check_in_range("creep.beta1", r.beta1, 0, 1e-3);
  check_in_range("creep.beta2", r.beta2, 0, 200);
  check_in_range("creep.activation_ratio", r.activation_ratio, 0, 1);
  check_in_range("creep.air_rate_factor", r.air_rate_factor, 0, 1e6);
  check_in_range("creep.max_days", r.max_days, 1e-9, 1e6);
  check_in_range("creep.step_fraction", r.step_fraction, 1e-3, 1);
  check_in_range("creep.max_damage_step", r.max_damage_step, 1e-4, 0.2);
  check_in_range("creep.equilibrium_ratio", r.equilibrium_ratio, 1e-8, 0.1);
  check_in_range("creep.max_equilibrium_cycles", r.max_equilibrium_cycles, 100, 1e7);
  check_in_range("creep.failure_strain", r.failure_strain, 1e-5, 0.2);
  check_in_range("creep.max_steps", r.max_steps, 1, 1e7);
  if (r.bond_force != "keep" && r.bond_force != "scale")
    throw InputError("config key 'creep.bond_force' must be keep or scale (got '" + r.bond_force + "')");
}

// the probe's instrument keys and the immersion's (solution, time, increments and their cost)
void validate_probe_and_corrosion(const Config& c) {
  const auto& probe = c.probe;
  const auto& corrosion = c.corrosion;
  const auto& simulation = c.simulation;
  const auto positive = check_positive;
  const auto nonneg = check_nonneg;
  if (!(probe.nmr_offset > -1 && probe.nmr_offset < 1)) throw InputError("config key 'probe.nmr_offset' must be in (-1, 1)");
  positive("probe.nmr_gain", probe.nmr_gain);
  check_in_range("probe.profile_bins", probe.profile_bins, 1, 1000);
  check_in_range("probe.map_cells", probe.map_cells, 2, 1000);
  {
    const auto& s = corrosion.solution;
    if (s != "air" && s != "pH3" && s != "pH5" && s != "pH7" && s != "distilled_water" && s != "custom")
      throw InputError("config key 'corrosion.solution': unknown solution '" + s +
                       "' (air, pH3, pH5, pH7, distilled_water, custom)");
  }
  // 10 years: the kinetics are fitted to 0-60 d (Table 6) and held beyond the vertex of Eq. 9; a corrosion
  // front steps its transport through every day (issue 30: 1e9 d was accepted)
  if (!(corrosion.days >= 0 && corrosion.days <= 3650))
    throw InputError("config key 'corrosion.days' must be in [0, 3650] d (got " + fmt_double(corrosion.days) +
                     "; the kinetics are fitted to 0-60 d, Table 6)");
  if (corrosion.increments < 1 || corrosion.increments > 1000000)
    throw InputError("config key 'corrosion.increments' must be in [1, 1e6] (got " + std::to_string(corrosion.increments) + ")");
  // the immersion's cost, as a test's: increments x relax_steps cycles (issue 30: 2e9 increments ran for minutes)
  if (simulation.max_cycles > 0 && static_cast<double>(corrosion.increments) * std::max(corrosion.relax_steps, 1) > simulation.max_cycles)
    throw InputError("config keys 'corrosion.increments' x 'corrosion.relax_steps' = " +
                     fmt_double(static_cast<double>(corrosion.increments) * std::max(corrosion.relax_steps, 1)) +
                     " cycles, above simulation.max_cycles = " + fmt_double(simulation.max_cycles) + " (--force lifts it)");
  if (corrosion.relax_steps < 0) throw InputError("config key 'corrosion.relax_steps' must be >= 0");
  nonneg("corrosion.confining_stress", corrosion.confining_stress);
}

// the run settings: damping, time step, skin, threads, blocks, checks
void validate_simulation(const SimulationConfig& simulation) {
  const auto positive = check_positive;
  const auto nonneg = check_nonneg;
  if (!(simulation.damping >= 0 && simulation.damping < 1))
    throw InputError("config key 'simulation.damping' must be in [0, 1) (got " + fmt_double(simulation.damping) + ")");
  if (!(simulation.timestep_safety > 0 && simulation.timestep_safety <= 1))
    throw InputError("config key 'simulation.timestep_safety' must be in (0, 1]");
  nonneg("simulation.timestep", simulation.timestep);
  check_in_range("simulation.density_scaling_factor", simulation.density_scaling_factor, 1.0, 100.0);
  positive("simulation.skin", simulation.skin);
  // a skin far below a percent of Rmin rebuilds the lists every cycle (a run that never ends); far above
  // two radii lists every particle with its whole neighbourhood (memory without end)
  if (!(simulation.skin >= 0.01 && simulation.skin <= 2.0))
    throw InputError("config key 'simulation.skin' must be in [0.01, 2] (a fraction of sample.rmin; default 0.3)");
  if (simulation.threads < 0 || simulation.threads > 1024)
    throw InputError("config key 'simulation.threads' must be in [0, 1024] (0: all cores)");
  if (simulation.blocks < 0 || simulation.blocks > 1024)
    throw InputError("config key 'simulation.blocks' must be in [0, 1024] (0: automatic)");
  if (simulation.check_interval < 1) throw InputError("config key 'simulation.check_interval' must be >= 1");
}

void validate_genesis(const GenesisConfig& genesis) {
  const auto positive = check_positive;
  const auto nonneg = check_nonneg;
  const auto in_range = check_in_range;
  if (!(genesis.target_porosity > 0.05 && genesis.target_porosity < 0.6))
    throw InputError("config key 'genesis.target_porosity' must be in (0.05, 0.6)");
  if (!(genesis.initial_radius_factor > 0.1 && genesis.initial_radius_factor <= 1.0))
    throw InputError("config key 'genesis.initial_radius_factor' must be in (0.1, 1]");
  if (genesis.expansion_steps < 0) throw InputError("config key 'genesis.expansion_steps' must be >= 0 (0: automatic)");
  nonneg("genesis.isotropic_stress", genesis.isotropic_stress);
  nonneg("genesis.wall_velocity", genesis.wall_velocity);
  positive("genesis.stress_tolerance", genesis.stress_tolerance);
  if (genesis.max_steps < 0) throw InputError("config key 'genesis.max_steps' must be >= 0 (0: automatic)");
  in_range("genesis.isotropic_stress_ratio", genesis.isotropic_stress_ratio, 1e-8, 1e-2);
  in_range("genesis.wall_speed_ratio", genesis.wall_speed_ratio, 1e-3, 1e3);
  in_range("genesis.relax_stress_ratio", genesis.relax_stress_ratio, 0.0, 1.0);
  in_range("genesis.expansion_cycles_per_diameter", genesis.expansion_cycles_per_diameter, 1, 1e4);
  in_range("genesis.max_cycles_per_diameter", genesis.max_cycles_per_diameter, 1, 1e5);
  in_range("genesis.relax_cycles_per_diameter", genesis.relax_cycles_per_diameter, 0, 1e4);
  nonneg("genesis.friction", genesis.friction);
  if (genesis.min_contacts < 0) throw InputError("config key 'genesis.min_contacts' must be >= 0");
  if (!(genesis.bond_gap > 0 && genesis.bond_gap <= 0.5))
    throw InputError("config key 'genesis.bond_gap' must be in (0, 0.5] (a fraction of Rmin; default 0.05): with 0 only "
                     "the pairs that happen to overlap at the instant of bonding are bonded and the sample is a fifth "
                     "as strong (a small sample: 52 MPa against 247), got " + fmt_double(genesis.bond_gap));
  nonneg("genesis.relax_stress", genesis.relax_stress);
  if (genesis.relax_steps < 0) throw InputError("config key 'genesis.relax_steps' must be >= 0");
}
}  // namespace

void Config::validate() const {
  auto positive = [](const char* key, double v) {
    if (!(v > 0)) throw InputError("config key '" + std::string(key) + "' must be > 0 (got " + fmt_double(v) + ")");
  };
  auto nonneg = [](const char* key, double v) {
    if (!(v >= 0)) throw InputError("config key '" + std::string(key) + "' must be >= 0 (got " + fmt_double(v) + ")");
  };
  if (seed < 0) throw InputError("config key 'seed' must be >= 0 (got " + std::to_string(seed) + ")");
  positive("sample.width", sample.width);
  positive("sample.height", sample.height);
  positive("sample.thickness", sample.thickness);
  positive("sample.rmin", sample.rmin);
  if (!(sample.radius_ratio >= 1.0))
    throw InputError("config key 'sample.radius_ratio' must be >= 1 (got " + fmt_double(sample.radius_ratio) + ")");
  positive("sample.density", sample.density);
  if (sample.rmin * sample.radius_ratio * 4 > std::min(sample.width, sample.height))
    throw InputError("config key 'sample.rmin' is too large for the sample size");
  positive("material.contact_modulus", material.contact_modulus);
  positive("material.stiffness_ratio", material.stiffness_ratio);
  nonneg("material.friction", material.friction);
  positive("material.wall_modulus", material.wall_modulus);
  nonneg("material.wall_friction", material.wall_friction);
  positive("material.bond_radius_multiplier", material.bond_radius_multiplier);
  if (material.bond_radius_multiplier > 1.0)
    throw InputError("config key 'material.bond_radius_multiplier' must be in (0, 1] (Rbar = lambda*min(R1,R2): the cement is at most as wide as the smaller grain; P&C 2004 use 1), got " + fmt_double(material.bond_radius_multiplier));
  positive("material.bond_modulus", material.bond_modulus);
  positive("material.bond_stiffness_ratio", material.bond_stiffness_ratio);
  positive("material.bond_normal_strength_mean", material.bond_normal_strength_mean);
  nonneg("material.bond_normal_strength_std", material.bond_normal_strength_std);
  // a scatter above the mean is a strength distribution that is mostly its truncation at 0 (issue 30:
  // std 1e12 gave a plausible 341 MPa peak from 1 tensile and 971 shear cracks)
  if (material.bond_normal_strength_std > material.bond_normal_strength_mean)
    throw InputError("config key 'material.bond_normal_strength_std' must be at most the mean (" +
                     fmt_double(material.bond_normal_strength_mean) + " Pa), got " + fmt_double(material.bond_normal_strength_std));
  if (material.bond_shear_strength_std > material.bond_shear_strength_mean)
    throw InputError("config key 'material.bond_shear_strength_std' must be at most the mean (" +
                     fmt_double(material.bond_shear_strength_mean) + " Pa), got " + fmt_double(material.bond_shear_strength_std));
  positive("material.bond_shear_strength_mean", material.bond_shear_strength_mean);
  nonneg("material.bond_shear_strength_std", material.bond_shear_strength_std);
  validate_genesis(genesis);
  validate_specimen(sample, test);
  if (corrosion.bond_force != "scale" && corrosion.bond_force != "keep")
    throw InputError("config key 'corrosion.bond_force' must be scale or keep (got '" + corrosion.bond_force + "')");
  if (!(material.strength_truncation_sigmas == 0 || (material.strength_truncation_sigmas >= 0.5 && material.strength_truncation_sigmas <= 10)))
    throw InputError("config key 'material.strength_truncation_sigmas' must be 0 (none) or in [0.5, 10] (got " +
                     fmt_double(material.strength_truncation_sigmas) + ")");
  if (test.peak_min_cracks < 0 || test.peak_min_cracks > 100000)
    throw InputError("config key 'test.peak_min_cracks' must be in [0, 100000] (got " + std::to_string(test.peak_min_cracks) + ")");
  if (!(test.onset_crack_fraction > 0 && test.onset_crack_fraction <= 0.5))
    throw InputError("config key 'test.onset_crack_fraction' must be in (0, 0.5] (got " + fmt_double(test.onset_crack_fraction) + ")");
  validate_simulation(simulation);
  nonneg("test.confining_stress", test.confining_stress);
  if (test.confining_stress > 1e9)
    throw InputError("config key 'test.confining_stress' must be at most 1e9 Pa (1 GPa), got " + fmt_double(test.confining_stress));
  if (!(test.servo_gain > 0 && test.servo_gain <= 1))
    throw InputError("config key 'test.servo_gain' must be in (0, 1]");
  nonneg("test.servo_max_velocity", test.servo_max_velocity);
  positive("test.servo_speed_factor", test.servo_speed_factor);
  if (!(test.servo_integral >= 0 && test.servo_integral <= 0.5))
    throw InputError("config key 'test.servo_integral' must be in [0, 0.5]");
  positive("test.confine_tolerance", test.confine_tolerance);
  if (test.confine_max_steps < 1) throw InputError("config key 'test.confine_max_steps' must be >= 1");
  positive("test.axial_strain_rate", test.axial_strain_rate);
  if (!(test.stop_at_fraction_of_peak > 0 && test.stop_at_fraction_of_peak < 1))
    throw InputError("config key 'test.stop_at_fraction_of_peak' must be in (0, 1)");
  if (!(test.max_axial_strain > 0 && test.max_axial_strain < 0.5))
    throw InputError("config key 'test.max_axial_strain' must be in (0, 0.5)");
  positive("test.record_strain_interval", test.record_strain_interval);
  // the test must be able to record a curve: at least 10 rows before the strain limit
  if (test.record_strain_interval > 0.1 * test.max_axial_strain)
    throw InputError("config keys 'test.record_strain_interval' (" + fmt_double(test.record_strain_interval) +
                     ") and 'test.max_axial_strain' (" + fmt_double(test.max_axial_strain) +
                     "): the strain limit must hold at least 10 recorded rows");
  if (test.max_axial_strain < 1e-4)
    throw InputError("config key 'test.max_axial_strain' must be >= 1e-4 (the peak of rock lies near 1e-3)");
  if (strain_per_wave_transit(specimen_box(*this), test.axial_strain_rate) > kQuasiStaticMax)
    throw InputError(quasi_static_message(specimen_box(*this), test.axial_strain_rate, kQuasiStaticMax, "test.axial_strain_rate"));
  if (!(test.modulus_fraction > 0 && test.modulus_fraction < 1))
    throw InputError("config key 'test.modulus_fraction' must be in (0, 1)");
  if (!(test.modulus_window > 0 && test.modulus_window < test.modulus_fraction))
    throw InputError("config key 'test.modulus_window' must be in (0, test.modulus_fraction)");
  positive("output.progress_seconds", output.progress_seconds);
  validate_probe_and_corrosion(*this);
  validate_time_processes(*this);
  if (genesis.isotropic_stress > 1e9)
    throw InputError("config key 'genesis.isotropic_stress' must be at most 1e9 Pa (1 GPa; it is a small seating stress, "
                     "default 1e6), got " + fmt_double(genesis.isotropic_stress));
  nonneg("simulation.max_cycles", simulation.max_cycles);
  nonneg("simulation.max_memory", simulation.max_memory);
  {  // a sample no machine holds, whatever the limits (an overflowing estimate read as 0 particles before)
    const Config box = specimen_box(*this);
    const double a = box.sample.rmin, b = a * box.sample.radius_ratio;
    const double n = (1.0 - box.genesis.target_porosity) * box.sample.width * box.sample.height /
                     (3.14159265358979323846 * (a * a + a * b + b * b) / 3.0);
    if (!(std::isfinite(n) && n <= 1e10))
      throw InputError("config keys 'sample.width', 'sample.height' (or 'sample.diameter') and 'sample.rmin' give " + fmt_double(n) +
                       " particles: more than 1e10 (about 12 TB); refused before anything runs");
  }
  if (simulation.max_memory > 0 && estimated_memory(*this) > simulation.max_memory) {
    std::ostringstream os;
    os << "the sample (sample.width " << sample.width << " m x sample.height " << sample.height << " m at sample.rmin "
       << sample.rmin << " m) would hold about " << estimated_particles(*this) << " particles, about "
       << estimated_memory(*this) / 1e9 << " GB, above simulation.max_memory = " << simulation.max_memory / 1e9
       << " GB: refused (raise simulation.max_memory; 0: no limit)";
    throw InputError(os.str());
  }
}

}  // namespace pcc
