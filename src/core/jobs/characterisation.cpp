// pcc_lab core: envelopes and the characterisation summary (characterisation.hpp).
#include "pcc_lab/jobs/characterisation.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace pcc {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / 3.14159265358979323846;

/// A finished run's JSON (null when absent or unreadable: the case is not done).
nlohmann::json read_run(const std::string& out_dir, const CampaignCase& c) {
  const std::string p = out_dir + "/runs/" + c.name() + ".json";
  nlohmann::json j;
  if (!fs::exists(p)) return j;
  try {
    std::ifstream(p) >> j;
  } catch (...) {
    return nlohmann::json();
  }
  return j.is_object() && j.contains("peak_axial_stress_mpa") ? j : nlohmann::json();
}

double num(const nlohmann::json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : kNaN;
}

struct Stat {
  double mean = kNaN, sd = kNaN;
  int n = 0;
};
Stat stat(const std::vector<double>& v) {
  Stat s;
  double sum = 0;
  for (double x : v) if (std::isfinite(x)) { sum += x; ++s.n; }
  if (s.n) s.mean = sum / s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double x : v) if (std::isfinite(x)) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / (s.n - 1));
  }
  return s;
}

double mpa(double pa) { return pa / 1e6; }
}  // namespace

std::vector<CampaignCase> envelope_cases(const Config& base, const std::vector<double>& confinements, int seeds) {
  if (seeds < 1) throw InputError("envelope: --seeds must be >= 1");
  std::set<double> distinct(confinements.begin(), confinements.end());
  if (distinct.size() < 2) throw InputError("envelope: --confinements needs two different confinements at least");
  std::vector<CampaignCase> out;
  for (double s3 : confinements) {
    if (!(s3 >= 0 && s3 <= 1e9)) throw InputError("envelope: --confinements must lie in [0, 1000] MPa");
    for (int k = 0; k < seeds; ++k) {
      CampaignCase c;
      c.solution = base.corrosion.solution;
      c.days = c.solution == "air" ? 0.0 : base.corrosion.days;
      c.seed = base.seed + k;
      c.test_type = s3 == 0 ? "ucs" : "biaxial";
      c.confining_stress = s3;
      out.push_back(c);
    }
  }
  return out;
}

std::vector<FailurePoint> failure_points(const std::string& out_dir, const std::vector<CampaignCase>& cases) {
  std::vector<FailurePoint> pts;
  for (const auto& c : cases) {
    if (c.test_type != "ucs" && c.test_type != "biaxial") continue;
    const auto j = read_run(out_dir, c);
    if (j.is_null()) continue;
    const double s1 = num(j, "peak_axial_stress_mpa") * 1e6;
    if (std::isfinite(s1)) pts.push_back({c.test_type == "ucs" ? 0.0 : c.confining_stress, s1, c.seed});
  }
  return pts;
}

nlohmann::ordered_json envelope_json(const EnvelopeFit& f) {
  nlohmann::ordered_json j;
  j["cohesion_mpa"] = mpa(f.mc.cohesion);
  j["cohesion_ci95_mpa"] = mpa(f.cohesion_ci95);
  j["friction_angle_deg"] = f.mc.friction_angle * kDeg;
  j["friction_angle_ci95_deg"] = f.friction_angle_ci95 * kDeg;
  j["mc_sigma_c_mpa"] = mpa(f.mc.sigma_c);
  j["mc_q"] = f.mc.q;
  j["mc_rms_residual_mpa"] = mpa(f.mc.rms_residual);
  j["hoek_brown_sigci_mpa"] = mpa(f.hb.sigma_ci);
  j["hoek_brown_sigci_ci95_mpa"] = mpa(f.hb_sigma_ci_ci95);
  j["hoek_brown_mi"] = f.hb.m_i;
  j["hoek_brown_mi_ci95"] = f.hb_m_i_ci95;
  j["hb_rms_residual_mpa"] = mpa(f.hb.rms_residual);
  j["points"] = f.mc.points;
  j["seeds"] = f.seeds;
  return j;
}

nlohmann::ordered_json run_envelope(const Config& base, const std::vector<double>& confinements, int seeds,
                                    const std::string& out_dir, int workers,
                                    const std::function<void(const std::string&)>& log) {
  const auto cases = envelope_cases(base, confinements, seeds);
  const CampaignReport r = run_cases(base, "envelope", cases, out_dir, workers, {}, log);
  const auto pts = failure_points(out_dir, cases);
  {
    std::ofstream pc(out_dir + "/envelope_points.csv");
    pc << "seed,sigma3_mpa,sigma1_mpa\n";
    for (const auto& p : pts) pc << p.seed << "," << mpa(p.sigma3) << "," << mpa(p.sigma1) << "\n";
  }
  nlohmann::ordered_json j;
  j["solution"] = base.corrosion.solution;
  j["days"] = base.corrosion.solution == "air" ? 0.0 : base.corrosion.days;
  {
    std::set<double> have;
    for (const auto& p : pts) have.insert(p.sigma3);
    if (have.size() >= 2) {
      const auto fit = envelope_json(fit_envelope(pts));
      for (const auto& kv : fit.items()) j[kv.key()] = kv.value();
    } else {
      j["error"] = "fewer than two confinements finished: no fit";
    }
  }
  j["cases"] = r.cases;
  j["ran"] = r.ran;
  j["skipped"] = r.skipped;
  j["failed"] = r.failed;
  j["wall_seconds"] = r.wall_seconds;
  j["points_csv"] = out_dir + "/envelope_points.csv";
  std::ofstream(out_dir + "/envelope.json") << j.dump(1) << "\n";
  return j;
}

namespace {
/// One characterisation row: a condition's strengths, ratios and envelope.
nlohmann::ordered_json condition_row(const std::string& out_dir, const std::vector<CampaignCase>& cc) {
  std::vector<double> ucs, br, dt, dp;
  std::set<std::int64_t> seeds;
  for (const auto& c : cc) {
    const auto j = read_run(out_dir, c);
    if (j.is_null()) continue;
    seeds.insert(c.seed);
    dp.push_back(num(j, "bond_damage"));
    if (c.test_type == "ucs") ucs.push_back(num(j, "ucs_mpa"));
    if (c.test_type == "brazilian") br.push_back(num(j, "tensile_strength_mpa"));
    if (c.test_type == "direct_tension") dt.push_back(num(j, "tensile_strength_mpa"));
  }
  const Stat u = stat(ucs), b = stat(br), d = stat(dt), p = stat(dp);
  nlohmann::ordered_json r;
  r["solution"] = cc.front().solution;
  r["days"] = cc.front().days;
  r["d_p"] = p.mean;
  r["ucs_mpa"] = u.mean;
  r["ucs_std_mpa"] = u.sd;
  r["tensile_strength_mpa"] = b.mean;
  r["direct_tension_mpa"] = d.mean;
  r["ucs_to_tensile"] = u.mean / b.mean;
  const auto pts = failure_points(out_dir, cc);
  std::set<double> conf;
  for (const auto& q : pts) conf.insert(q.sigma3);
  const auto env = conf.size() >= 2 ? envelope_json(fit_envelope(pts)) : nlohmann::ordered_json();
  auto e = [&](const char* k) { return env.contains(k) ? env[k] : nlohmann::ordered_json(kNaN); };
  r["cohesion_mpa"] = e("cohesion_mpa");
  r["friction_angle_deg"] = e("friction_angle_deg");
  r["hoek_brown_sigci_mpa"] = e("hoek_brown_sigci_mpa");
  r["hoek_brown_mi"] = e("hoek_brown_mi");
  r["seeds"] = static_cast<int>(seeds.size());
  // beyond the contract's columns
  r["tensile_strength_std_mpa"] = b.sd;
  r["direct_tension_std_mpa"] = d.sd;
  r["ucs_to_direct_tension"] = u.mean / d.mean;
  r["cohesion_ci95_mpa"] = e("cohesion_ci95_mpa");
  r["friction_angle_ci95_deg"] = e("friction_angle_ci95_deg");
  r["hoek_brown_sigci_ci95_mpa"] = e("hoek_brown_sigci_ci95_mpa");
  r["hoek_brown_mi_ci95"] = e("hoek_brown_mi_ci95");
  r["mc_rms_residual_mpa"] = e("mc_rms_residual_mpa");
  r["hb_rms_residual_mpa"] = e("hb_rms_residual_mpa");
  r["envelope_points"] = static_cast<int>(pts.size());
  return r;
}

std::string cell(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number() && std::isfinite(v.get<double>())) {
    std::ostringstream os;
    os.precision(6);
    os << v.get<double>();
    return os.str();
  }
  return "";  // NaN / null: not measured (no finished run)
}
}  // namespace

void write_characterisation(const std::string& out_dir, const std::vector<CampaignCase>& cases) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<CampaignCase>> by;
  for (const auto& c : cases) {
    if (!by.count(c.condition())) order.push_back(c.condition());
    by[c.condition()].push_back(c);
  }
  std::vector<nlohmann::ordered_json> rows;
  for (const auto& k : order) rows.push_back(condition_row(out_dir, by[k]));
  std::ofstream csv(out_dir + "/characterisation.csv"), md(out_dir + "/characterisation.md");
  bool first = true;
  for (const auto& r : rows) {
    if (first) {
      std::string head, rule;
      for (const auto& kv : r.items()) {
        head += (head.empty() ? "" : ",") + kv.key();
        md << "| " << kv.key() << " ";
        rule += "|---";
      }
      csv << head << "\n";
      md << "|\n" << rule << "|\n";
      first = false;
    }
    std::string line;
    bool lead = true;
    for (const auto& kv : r.items()) {
      line += (lead ? "" : ",") + cell(kv.value());
      md << "| " << cell(kv.value()) << " ";
      lead = false;
    }
    csv << line << "\n";
    md << "|\n";
  }
  std::ofstream pc(out_dir + "/characterisation_points.csv");
  pc << "solution,days,seed,test_type,sigma3_mpa,sigma1_mpa,strength_mpa\n";
  for (const auto& c : cases) {
    const auto j = read_run(out_dir, c);
    if (j.is_null()) continue;
    const double strength = c.test_type == "ucs" ? num(j, "ucs_mpa")
                            : c.test_type == "biaxial" ? num(j, "peak_axial_stress_mpa")
                                                       : num(j, "tensile_strength_mpa");
    pc << c.solution << "," << c.days << "," << c.seed << "," << c.test_type << ","
       << (c.test_type == "biaxial" ? mpa(c.confining_stress) : 0.0) << "," << num(j, "peak_axial_stress_mpa") << ","
       << strength << "\n";
  }
}

}  // namespace pcc
