// pcc_lab core: campaigns (Table 7 matrix -> Table 8 summary).
#include "pcc_lab/jobs/campaign.hpp"

#include <algorithm>
#include <tuple>
#include <cstdio>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "pcc_lab/jobs/app.hpp"
#include "pcc_lab/jobs/characterisation.hpp"
#include "pcc_lab/io/hdf5_io.hpp"
#include "pcc_lab/base/schema.hpp"
#include "pcc_lab/jobs/slurm.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace pcc {

void make_campaign_dirs(const std::string& out_dir);  // below

std::string CampaignCase::condition() const {
  std::ostringstream os;
  os << solution << "_" << days << "d";
  return os.str();
}

std::string CampaignCase::name() const {
  std::ostringstream os;
  if (test_type.empty()) {
    os << solution << "_beta" << static_cast<int>(std::lround(beta_deg)) << "_seed" << seed;
  } else {
    os << condition() << "_";
    if (test_type == "biaxial") os << "triaxial" << confining_stress / 1e6 << "mpa";
    else os << test_type;
    os << "_seed" << seed;
  }
  return os.str();
}

std::string CampaignCase::shape() const { return test_type == "brazilian" ? "disc" : "rectangle"; }

namespace {
void check_matrix_name(const std::string& matrix) {
  if (matrix != "table7" && matrix != "characterisation")
    throw InputError("unknown campaign matrix '" + matrix + "' (table7, characterisation)");
}

/// The characterisation matrix: for each condition, the standard tests and the envelope's triaxial series.
std::vector<CampaignCase> characterisation_cases(const SchemaMatrix& m, int seeds, std::int64_t first_seed) {
  std::vector<CampaignCase> out;
  for (const auto& cond : m.conditions) {
    std::vector<std::pair<std::string, double>> tests;
    for (const auto& t : m.tests) tests.emplace_back(t, 0.0);
    for (double s3 : m.envelope_confinements) tests.emplace_back("biaxial", s3);
    for (const auto& t : tests)
      for (int k = 0; k < seeds; ++k) {
        CampaignCase c;
        c.solution = cond.first;
        c.days = cond.second;
        c.seed = first_seed + k;
        c.test_type = t.first;
        c.confining_stress = t.second;
        out.push_back(c);
      }
  }
  return out;
}
}  // namespace

double campaign_default_confinement(const std::string& matrix) {
  check_matrix_name(matrix);
  return data_schema().matrix(matrix).default_confinement;  // table7: 0 (config/schema.yaml, docs/model.md)
}

std::vector<CampaignCase> campaign_matrix(const std::string& matrix, int seeds, std::int64_t first_seed) {
  check_matrix_name(matrix);
  if (seeds < 1) throw InputError("campaign: seeds must be >= 1");
  const SchemaMatrix& m = data_schema().matrix(matrix);  // the matrix of config/schema.yaml
  if (!m.conditions.empty()) return characterisation_cases(m, seeds, first_seed);
  if (m.days.size() != 1) throw InputError("data schema: matrix " + matrix + " needs one immersion time");
  std::vector<CampaignCase> out;
  for (const std::string& s : m.solutions)
    for (double b : m.betas_deg)
      for (int k = 0; k < seeds; ++k) {
        CampaignCase c;
        c.solution = s;
        c.beta_deg = b;
        c.days = s == "air" ? 0.0 : m.days[0];
        c.seed = first_seed + k;
        out.push_back(c);
      }
  return out;
}

namespace {
/// Mean and sample standard deviation (ddof 1) of the finite values (NaN / 0 when there are none / one).
double finite_mean(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) { s += x; ++n; }
  return n ? s / n : std::nan("");
}
double finite_stdev(const std::vector<double>& v) {
  const double m = finite_mean(v);
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) { s += (x - m) * (x - m); ++n; }
  return n > 1 ? std::sqrt(s / (n - 1)) : 0.0;
}
}  // namespace

namespace {

/// One run of a Table 8 summary: its case and its JSON, or the reason it failed (never averaged in).
struct Table8Entry {
  CampaignCase c;
  std::string name;
  nlohmann::json j;
  std::string failed;
};

/// The runs of a `pcc_lab campaign` folder: OUT/runs/<case>.json (or <case>.failed.json), in matrix order.
std::vector<Table8Entry> entries_from_cases(const std::string& out_dir, const std::vector<CampaignCase>& cases) {
  std::vector<Table8Entry> out;
  for (const auto& c : cases) {
    Table8Entry e{c, c.name(), {}, {}};
    std::ifstream f(out_dir + "/runs/" + c.name() + ".json");
    if (!f) {
      std::ifstream ff(out_dir + "/runs/" + c.name() + ".failed.json");
      if (!ff) continue;
      nlohmann::json fj;
      try { ff >> fj; } catch (...) {}
      // a 0-byte or truncated file (a full disk, issue 30) is a failed run of unknown reason, not an error
      e.failed = fj.is_object() ? fj.value("reason", std::string("unknown")) : std::string("unknown (unreadable .failed.json)");
    } else {
      try { f >> e.j; } catch (...) { continue; }
    }
    out.push_back(std::move(e));
  }
  return out;
}

/// Every flawed two-flaw run in a folder of JSONs: the campaign's runs (`case`, `beta_deg`) or the ROS load
/// frame's test files (`result`, `flaws.layout` two_flaw_beta<deg>, `solution`; a result other than done is
/// a failed run), ordered as the table7 matrix (solution, beta, seed).
std::vector<Table8Entry> entries_from_folder(const std::string& dir) {
  const auto& m = data_schema().matrix("table7");
  std::vector<Table8Entry> out;
  std::error_code ec;
  for (const auto& de : fs::directory_iterator(dir, ec)) {
    const std::string fn = de.path().filename().string();
    if (de.path().extension() != ".json") continue;
    const bool failed_file = fn.size() > 12 && fn.compare(fn.size() - 12, 12, ".failed.json") == 0;
    nlohmann::json j;
    try {
      std::ifstream(de.path()) >> j;
    } catch (...) {
      continue;
    }
    if (!j.is_object()) continue;
    Table8Entry e;
    e.name = de.path().stem().string();
    if (failed_file) {  // a campaign's failed case: <solution>_beta<deg>_seed<N>.failed.json
      const std::string cname = j.value("case", std::string());
      const auto b = cname.rfind("_beta"), sd = cname.rfind("_seed");
      if (b == std::string::npos || sd == std::string::npos || sd < b) continue;
      e.name = cname;
      e.c.solution = cname.substr(0, b);
      e.c.beta_deg = std::atof(cname.c_str() + b + 5);
      e.c.seed = std::atoll(cname.c_str() + sd + 5);
      e.failed = j.value("reason", std::string("unknown"));
      out.push_back(std::move(e));
      continue;
    }
    std::string layout = j.contains("flaws") && j["flaws"].is_object() ? j["flaws"].value("layout", std::string()) : std::string();
    const std::string prefix = m.flaw_layout;
    if (j.contains("beta_deg") && j["beta_deg"].is_number()) e.c.beta_deg = j["beta_deg"].get<double>();
    else if (layout.rfind(prefix, 0) == 0) e.c.beta_deg = std::atof(layout.c_str() + prefix.size());
    else continue;  // not a flawed two-flaw run
    e.c.solution = j.value("solution", std::string());
    if (e.c.solution.empty() && j.contains("protocol") && j["protocol"].is_object()) e.c.solution = j["protocol"].value("solution", std::string("?"));
    e.c.seed = j.value("seed", std::int64_t{0});
    if (j.contains("result") && j["result"].is_string() && j["result"] != "done")
      e.failed = j.value("message", j["result"].get<std::string>());
    else if (!j.contains("peak_axial_stress_mpa"))
      continue;
    e.j = std::move(j);
    out.push_back(std::move(e));
  }
  auto rank = [&](const std::string& sol) {
    const auto it = std::find(m.solutions.begin(), m.solutions.end(), sol);
    return static_cast<int>(it - m.solutions.begin());
  };
  std::sort(out.begin(), out.end(), [&](const Table8Entry& x, const Table8Entry& y) {
    return std::make_tuple(rank(x.c.solution), x.c.solution, std::lround(x.c.beta_deg), x.c.seed, x.name) <
           std::make_tuple(rank(y.c.solution), y.c.solution, std::lround(y.c.beta_deg), y.c.seed, y.name);
  });
  return out;
}

/// table8.csv, table8.md and table8_details.csv of these runs (the one writer of Table 8: the CLI campaign and
/// the ROS campaign, scripts/run_campaign.py, both call it).
void write_table8_entries(const std::string& out_dir, const std::vector<Table8Entry>& entries) {
  const auto mean = finite_mean;
  const auto stdev = finite_stdev;
  struct Acc {
    std::vector<double> peak, si, n1, sf, n1f, coal_ratio, tip_ratio, before, conf;
    int coalesced = 0, pre_peak = 0, linked = 0, tips_cracked = 0, tips_tensile = 0, first_tensile = 0, failed = 0;
  };
  std::map<std::pair<std::string, int>, Acc> acc;
  std::vector<std::pair<std::string, int>> order;
  std::ofstream det(out_dir + "/table8_details.csv");
  det << "case,solution,beta_deg,seed,confinement_mpa,cracks_before_loading,peak_axial_stress_mpa,crack_initiation_stress_mpa,n1,first_crack_mode,coalescence,"
         "coalescence_stress_mpa,coalescence_ratio,coalescence_pre_peak,coalescence_stage,bridge_cracks,flaws_linked,"
         "first_tip_crack_stress_mpa,first_tip_crack_mode,tips_first_tensile,early_cracks_at_tips,early_tensile,"
         "early_shear,tensile_cracks,shear_cracks,bond_damage,first_bond_break_stress_mpa,n1_first_break\n";
  std::vector<std::string> failures;
  for (const auto& e : entries) {
    const auto& c = e.c;
    const auto key0 = std::make_pair(c.solution, static_cast<int>(std::lround(c.beta_deg)));
    if (!e.failed.empty()) {  // reported, never averaged in
      if (!acc.count(key0)) order.push_back(key0);
      ++acc[key0].failed;
      failures.push_back(e.name + ": " + e.failed);
      continue;
    }
    const nlohmann::json& j = e.j;
    auto key = std::make_pair(c.solution, static_cast<int>(std::lround(c.beta_deg)));
    if (!acc.count(key)) order.push_back(key);
    Acc& a = acc[key];
    const double peak = j.value("peak_axial_stress_mpa", std::nan(""));
    const double si = j["crack_initiation_stress_mpa"].is_number() ? j["crack_initiation_stress_mpa"].get<double>() : std::nan("");
    const double n1 = j.contains("n1") && j["n1"].is_number() ? j["n1"].get<double>() : si / peak;
    // the first break; a run written before the onset definition (no first_bond_break_stress_mpa) has it as
    // its crack_initiation_stress_mpa
    const double sf = j.contains("first_bond_break_stress_mpa")
                          ? (j["first_bond_break_stress_mpa"].is_number() ? j["first_bond_break_stress_mpa"].get<double>() : std::nan(""))
                          : si;
    a.peak.push_back(peak);
    a.si.push_back(si);
    a.n1.push_back(n1);
    a.sf.push_back(sf);
    a.n1f.push_back(sf / peak);
    const double conf = j.value("confining_stress_mpa", std::nan(""));
    a.conf.push_back(conf);
    a.before.push_back(j.value("cracks_before_loading", 0.0));
    auto num = [&](const char* k) { return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan(""); };
    auto str = [&](const char* k) { return j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : std::string("none"); };
    const bool co = j.value("coalescence", false), pre = j.value("coalescence_pre_peak", false);
    a.coalesced += co;
    a.pre_peak += co && pre;
    a.linked += j.value("flaws_linked", false);
    if (co) a.coal_ratio.push_back(num("coalescence_ratio"));
    a.first_tensile += str("first_crack_mode") == "tensile";
    if (j.contains("tips") && j["tips"].is_array())
      for (const auto& t : j["tips"]) {
        if (!t.contains("first_mode") || t["first_mode"] == "none") continue;
        ++a.tips_cracked;
        a.tips_tensile += t["first_mode"] == "tensile";
        if (t["first_ratio"].is_number()) a.tip_ratio.push_back(t["first_ratio"].get<double>());
      }
    det << e.name << "," << c.solution << "," << key.second << "," << c.seed << "," << conf << ","
        << j.value("cracks_before_loading", 0) << "," << peak << "," << si << "," << n1 << ","
        << str("first_crack_mode") << "," << (co ? 1 : 0) << "," << num("coalescence_stress_mpa") << ","
        << num("coalescence_ratio") << "," << (pre ? 1 : 0) << "," << str("coalescence_stage") << ","
        << j.value("bridge_cracks", 0) << "," << (j.value("flaws_linked", false) ? 1 : 0) << ","
        << num("first_tip_crack_stress_mpa") << "," << str("first_tip_crack_mode") << "," << j.value("tips_first_tensile", 0)
        << "," << j.value("early_cracks_at_tips", 0) << "," << j.value("early_tensile", 0) << "," << j.value("early_shear", 0)
        << "," << j.value("tensile_cracks", 0) << "," << j.value("shear_cracks", 0) << "," << j.value("bond_damage", 0.0)
        << "," << sf << "," << sf / peak << "\n";
  }
  std::ofstream csv(out_dir + "/table8.csv"), md(out_dir + "/table8.md");
  csv << "solution,beta_deg,runs,peak_mean_mpa,peak_std_mpa,sigma_i_mean_mpa,n1_mean,confinement_mpa,sigma_first_mean_mpa,n1_first_mean\n";
  md << "| solution | beta (deg) | runs | peak mean (MPa) | peak std (MPa) | sigma_i mean (MPa) | n1 mean | first break mean (MPa) | n1 first break "
        "| bridge coalesced (pre-peak) | coalescence / peak | first tip cracks tensile | first tip crack / peak "
        "| first cracks tensile | flaws linked anywhere | confinement (MPa) | cracks before loading | failed |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& k : order) {
    const Acc& a = acc[k];
    char line[512];
    std::snprintf(line, sizeof line, "%s,%d,%zu,%.2f,%.2f,%.2f,%.3f,%.2f,%.2f,%.3f\n", k.first.c_str(), k.second, a.peak.size(),
                  mean(a.peak), stdev(a.peak), mean(a.si), mean(a.n1), mean(a.conf), mean(a.sf), mean(a.n1f));
    csv << line;
    const double cr = mean(a.coal_ratio);
    char crs[32];
    if (std::isfinite(cr)) std::snprintf(crs, sizeof crs, "%.2f", cr);
    else std::snprintf(crs, sizeof crs, "-");
    std::snprintf(line, sizeof line,
                  "| %s | %d | %zu | %.2f | %.2f | %.2f | %.3f | %.2f | %.3f | %d/%zu (%d) | %s | %d/%d | %.2f | %d/%zu | %d/%zu | %.2f | %.1f | %d |\n",
                  k.first.c_str(), k.second, a.peak.size(), mean(a.peak), stdev(a.peak), mean(a.si), mean(a.n1), mean(a.sf),
                  mean(a.n1f), a.coalesced,
                  a.peak.size(), a.pre_peak, crs, a.tips_tensile, a.tips_cracked, mean(a.tip_ratio), a.first_tensile,
                  a.peak.size(), a.linked, a.peak.size(), mean(a.conf), mean(a.before), a.failed);
    md << line;
  }
  if (!failures.empty()) {
    md << "\nFailed runs (not averaged in):\n";
    for (const auto& f : failures) md << "- " << f << "\n";
  }
}

}  // namespace

void write_table8(const std::string& out_dir, const std::vector<CampaignCase>& cases) {
  write_table8_entries(out_dir, entries_from_cases(out_dir, cases));
}

int write_table8_from_folder(const std::string& runs_dir, const std::string& out_dir) {
  if (!fs::is_directory(runs_dir)) throw InputError("campaign summary: no folder " + runs_dir);
  const auto entries = entries_from_folder(runs_dir);
  write_table8_entries(out_dir, entries);
  return static_cast<int>(entries.size());
}

namespace {

/// One campaign: its folder, cases and counters; the stages of run_campaign.
struct CampaignRun {
  const Config& base;
  std::string matrix, out_dir, flaw_layout;
  std::vector<CampaignCase> cases;
  std::function<void(const std::string&)> log;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::atomic<int> ran{0}, skipped{0}, failed{0}, generated{0};
  std::mutex log_mx;
  std::map<std::string, std::string> sample_error;  // by sample stem (sample_stem)
  /// Threads of each run: simulation.threads of the base (the CLI sets 1 unless --threads is given; 0: the
  /// cores shared out among the workers). The results do not depend on it (bit-identical on any count).
  int run_threads = 1;

  CampaignRun(const Config& b, std::string m, std::string out, std::string flaws, std::vector<CampaignCase> c,
              std::function<void(const std::string&)> l)
      : base(b), matrix(std::move(m)), out_dir(std::move(out)), flaw_layout(std::move(flaws)), cases(std::move(c)),
        log(std::move(l)) {}

  /// The virgin sample a case starts from, relative to out_dir: samples/seed_N.h5, samples/disc_seed_N.h5.
  static std::string sample_stem(const CampaignCase& c) {
    return std::string("samples/") + (c.shape() == "disc" ? "disc_" : "") + "seed_" + std::to_string(c.seed);
  }

  /// The counters so far, for `cases` cases.
  CampaignReport report(int n) const {
    CampaignReport rep;
    rep.cases = n;
    rep.ran = ran;
    rep.skipped = skipped;
    rep.failed = failed;
    rep.samples_generated = generated;
    rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
  }

  void say(const std::string& m) {
    std::lock_guard<std::mutex> l(log_mx);
    if (log) log(m);
  }

  /// 0. The loading condition and the test keys of the folder: a resumed campaign must not mix conditions.
  void check_condition() {
    nlohmann::ordered_json cond;
    cond["matrix"] = matrix;
    for (const auto& info : config_keys())
      if (info.key.rfind("test.", 0) == 0 || info.key.rfind("corrosion.", 0) == 0) cond[info.key] = base.get(info.key);
    const std::string cp = out_dir + "/campaign.json";
    if (fs::exists(cp)) {
      nlohmann::json old;
      try {
        std::ifstream(cp) >> old;
      } catch (...) {
        throw InputError("campaign: cannot read " + cp);
      }
      for (const auto& kv : cond.items())
        if (kv.key() != "corrosion.solution" && kv.key() != "corrosion.days" &&
            old.value(kv.key(), nlohmann::json()).dump() != kv.value().dump())
          throw InputError("campaign: " + out_dir + " holds runs made with another '" + kv.key() + "' (" +
                           old.value(kv.key(), nlohmann::json()).dump() + ", now " + kv.value().dump() +
                           "); use another --out");
    } else {  // atomically: the tasks of a Slurm array may start together
      const std::string tmp = cp + ".tmp." + std::to_string(::getpid());
      std::ofstream(tmp) << cond.dump(1) << "\n";
      fs::rename(tmp, cp);
    }
  }

  /// The keys that make a seed's sample (recorded in its sidecar seed_N.json).
  nlohmann::ordered_json sample_keys(const CampaignCase& c) const {
    nlohmann::ordered_json k;
    k["seed"] = c.seed;
    const Config cfg = sample_config(c);
    for (const auto& info : config_keys())
      if (info.key.rfind("sample.", 0) == 0 || info.key.rfind("genesis.", 0) == 0 || info.key.rfind("material.", 0) == 0)
        k[info.key] = cfg.get(info.key);
    return k;
  }
  Config sample_config(const CampaignCase& c) const {
    Config cfg = base;
    cfg.seed = c.seed;
    cfg.sample.shape = c.shape();
    cfg.simulation.threads = run_threads;
    cfg.output.progress = false;
    return cfg;
  }

  /// The virgin sample of one case's seed and shape: reused when present and made with the same keys, else
  /// generated.
  /// An exclusive lock on a file for the life of the object (flock: local and NFSv4 file systems): the
  /// tasks of a Slurm array that share a seed make its sample once.
  struct FileLock {
    int fd = -1;
    explicit FileLock(const std::string& path) {
      fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
      if (fd >= 0 && ::flock(fd, LOCK_EX) != 0) {
        ::close(fd);
        fd = -1;
      }
    }
    ~FileLock() {
      if (fd >= 0) ::close(fd);  // closing releases the lock
    }
  };

  void make_sample(const CampaignCase& c) {
    const std::string rel = sample_stem(c), stem = out_dir + "/" + rel;
    const auto keys = sample_keys(c);
    const FileLock lock(stem + ".lock");
    try {
      if (fs::exists(stem + ".h5") && fs::exists(stem + ".json")) {
        nlohmann::json side;
        std::ifstream(stem + ".json") >> side;
        for (const auto& kv : keys.items())
          if (!side.contains("keys") || side["keys"].value(kv.key(), nlohmann::json()).dump() != kv.value().dump()) {
            // a sample from before sample.shape was a key is a rectangle: the same sample
            if (kv.key() == "sample.shape" && kv.value() == "rectangle" && side.contains("keys") && !side["keys"].contains(kv.key()))
              continue;
            throw InputError("campaign: " + stem + ".h5 was made with another '" + kv.key() +
                             "'; use another --out or delete the sample");
          }
        say("sample " + rel + ": reused " + stem + ".h5");
        return;
      }
      auto j = run_genesis_job(sample_config(c), stem + ".h5.tmp");
      fs::rename(stem + ".h5.tmp", stem + ".h5");
      nlohmann::ordered_json side;
      side["keys"] = keys;
      side["genesis"] = j;
      side["genesis"]["sample_file"] = rel + ".h5";
      std::ofstream(stem + ".json.tmp") << side.dump(1) << "\n";
      fs::rename(stem + ".json.tmp", stem + ".json");
      ++generated;
      std::ostringstream os;
      os << "sample " << rel << ": " << j["particles"].get<std::int64_t>() << " disks, " << j["wall_seconds"].get<double>() << " s";
      say(os.str());
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> l(log_mx);
      sample_error[rel] = e.what();
      if (log) log("FAILED sample " + rel + ": " + e.what());
    }
  }

  /// 1. One virgin sample per seed and shape, generated once (in parallel) and reused on resume; a sample
  /// made with other keys is the user's error: stop before any case runs.
  void make_samples(int workers) {
    std::vector<CampaignCase> need;  // one case per distinct sample
    for (const auto& c : cases)
      if (std::none_of(need.begin(), need.end(), [&](const CampaignCase& o) { return sample_stem(o) == sample_stem(c); }))
        need.push_back(c);
    std::atomic<std::size_t> next_sample{0};
    auto worker = [&]() {
      for (std::size_t q; (q = next_sample++) < need.size();) make_sample(need[q]);
    };
    std::vector<std::thread> pool;
    for (int w = 0; w < std::max(1, std::min<int>(workers, static_cast<int>(need.size()))); ++w) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    for (const auto& kv : sample_error)
      if (kv.second.find("was made with another") != std::string::npos) throw InputError(kv.second);
  }

  /// The run of a case.
  BiaxialJob make_job(const CampaignCase& c, const std::string& stem) const {
    BiaxialJob job;
    job.config = base;
    job.sample_file = out_dir + "/" + sample_stem(c) + ".h5";
    job.config.seed = c.seed;
    job.config.simulation.threads = run_threads;
    job.config.output.progress = false;
    job.config.corrosion.solution = c.solution;
    job.config.corrosion.days = c.days;
    if (!c.test_type.empty()) {  // characterisation: the case's test on its specimen
      job.config.test.type = c.test_type;
      job.config.sample.shape = c.shape();
      job.config.test.confining_stress = c.test_type == "biaxial" && c.confining_stress >= 0 ? c.confining_stress : 0.0;
    }
    if (!flaw_layout.empty()) {
      std::ostringstream lay;
      lay << flaw_layout << static_cast<int>(std::lround(c.beta_deg));
      job.flaw_layout = lay.str();
    }
    job.result_file = stem + ".h5";
    return job;
  }

  /// The hash of a job's effective config (every key that changes its numbers: not the thread count, the
  /// progress output or the cost limits), recorded in its JSON as config_hash.
  static std::string run_hash(const BiaxialJob& job) {
    Config c = job.config;
    const Config d{};
    c.simulation.threads = d.simulation.threads;
    c.simulation.max_cycles = d.simulation.max_cycles;
    c.simulation.max_memory = d.simulation.max_memory;
    c.output = d.output;
    const std::string text = c.to_yaml() + "\nflaw_layout: " + job.flaw_layout + "\n";
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bit (an identity check, not a security hash)
    for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return std::string(buf);
  }

  /// Resumable: a finished case has its JSON (written last) made with the same config; true to skip it.
  bool already_done(const CampaignCase& c, const std::string& stem) {
    if (!fs::exists(stem + ".json")) return false;
    bool whole = false;
    std::string hash;
    try {
      nlohmann::json jj;
      std::ifstream(stem + ".json") >> jj;
      whole = jj.is_object() && jj.contains("peak_axial_stress_mpa") && jj.value("case", std::string()) == c.name();
      hash = jj.value("config_hash", std::string());
    } catch (...) {
    }
    const std::string want = run_hash(make_job(c, stem));
    if (whole && (hash.empty() || hash == want)) {
      ++skipped;
      say("skip " + c.name() + (hash.empty() ? " (done; a run from before config hashes: kept)" : " (done)"));
      return true;
    }
    if (whole) say("rerun " + c.name() + ": made with another config (hash " + hash + ", now " + want + ")");
    else say("rerun " + c.name() + ": its JSON is unreadable or incomplete");  // a truncated file is not a result
    fs::remove(stem + ".json");
    return false;
  }

  void fail(const CampaignCase& c, const std::string& stem, const std::string& why) {
    ++failed;
    nlohmann::ordered_json fj;
    fj["case"] = c.name();
    fj["reason"] = why;
    {  // atomically: a full disk leaves no 0-byte file that the summary would have to read (issue 30)
      const std::string tmp = stem + ".failed.json.tmp";
      std::ofstream f(tmp);
      f << fj.dump() << "\n";
      f.close();
      std::error_code ec;
      if (f) fs::rename(tmp, stem + ".failed.json", ec);
      else fs::remove(tmp, ec);
    }
    say("FAILED " + c.name() + ": " + why);
  }

  /// 2. Case k: skipped when done, failed when its sample failed, else run and its JSON written last.
  void run_case(std::size_t k) {
    const auto& c = cases[k];
    const std::string stem = out_dir + "/runs/" + c.name();
    if (already_done(c, stem)) return;
    if (sample_error.count(sample_stem(c))) return fail(c, stem, sample_stem(c) + ": " + sample_error.at(sample_stem(c)));
    try {
      BiaxialJob job = make_job(c, stem);
      PhaseSeconds ps;
      auto j = run_biaxial_job(job, {}, &ps);
      // where the run's time went (issue 29; wall time, like wall_seconds: not part of the results)
      j["phase_seconds"] = {{"sample", ps.sample}, {"flaws", ps.flaws}, {"corrosion", ps.corrosion}, {"test", ps.test}};
      j["case"] = c.name();
      j["config_hash"] = run_hash(job);
      j["beta_deg"] = c.beta_deg;
      j["sample_file"] = sample_stem(c) + ".h5";  // relative to the campaign folder
      if (!c.test_type.empty()) j["condition"] = c.condition();
      std::ofstream f(stem + ".json.tmp");
      f << j.dump() << "\n";
      f.close();
      fs::rename(stem + ".json.tmp", stem + ".json");
      fs::remove(stem + ".failed.json");
      ++ran;
      std::ostringstream os;
      os << "done " << c.name() << ": peak " << j["peak_axial_stress_mpa"].get<double>() << " MPa";
      if (j.contains("n1")) os << ", n1 " << (j["n1"].is_number() ? j["n1"].get<double>() : std::nan(""));
      os << " (" << (k + 1) << "/" << cases.size() << ")";
      // elapsed, and the ETA at this campaign's pace (the runs ahead include any that will be skipped)
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double ahead = static_cast<double>(cases.size()) - static_cast<double>(k + 1);
      os.setf(std::ios::fixed);
      os.precision(0);
      os << ", elapsed " << el << " s, ETA " << (ran > 0 ? el / static_cast<double>(ran) * ahead : 0.0) << " s";
      say(os.str());
    } catch (const std::exception& e) {
      fail(c, stem, e.what());
    }
  }
};

}  // namespace

CampaignReport run_cases(const Config& base, const std::string& label, const std::vector<CampaignCase>& cases,
                         const std::string& out_dir, int workers, const std::string& flaw_layout,
                         const std::function<void(const std::string&)>& log) {
  CampaignRun run(base, label, out_dir, flaw_layout, cases, log);
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  run.run_threads = base.simulation.threads > 0 ? base.simulation.threads : std::max(1, cores / std::max(1, workers));
  make_campaign_dirs(out_dir);
  run.check_condition();
  run.make_samples(workers);
  std::atomic<std::size_t> next{0};
  auto worker = [&]() {
    for (std::size_t k; (k = next++) < run.cases.size();) run.run_case(k);
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < std::max(1, workers); ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return run.report(static_cast<int>(run.cases.size()));
}

/// OUT/runs and OUT/samples; a folder that cannot be made (read-only, not a folder) is the user's input
/// error naming --out (it was an internal error, exit 1: issue 30).
void make_campaign_dirs(const std::string& out_dir) {
  for (const char* sub : {"/runs", "/samples"}) {
    std::error_code ec;
    fs::create_directories(out_dir + sub, ec);
    if (ec) throw InputError("campaign --out '" + out_dir + "': cannot create " + out_dir + sub + ": " + ec.message());
    const std::string probe = out_dir + sub + "/.write_probe." + std::to_string(::getpid());  // one per task: tasks run side by side
    std::ofstream(probe) << "";
    if (!fs::exists(probe, ec)) throw InputError("campaign --out '" + out_dir + "': " + out_dir + sub + " is not writable");
    fs::remove(probe, ec);
  }
}

CampaignReport run_campaign_task(const Config& base, const std::string& matrix, const std::string& out_dir, int seeds, int task,
                                 const std::function<void(const std::string&)>& log) {
  const auto cases = campaign_matrix(matrix, seeds, base.seed);
  if (task < 0 || task >= static_cast<int>(cases.size()))
    throw InputError("campaign --task: " + std::to_string(task) + " is not a case of the matrix (0.." + std::to_string(cases.size() - 1) + ")");
  const SchemaMatrix& m = data_schema().matrix(matrix);
  CampaignRun run(base, matrix, out_dir, m.flaw_layout, cases, log);
  make_campaign_dirs(out_dir);
  run.check_condition();
  run.make_sample(cases[task]);
  for (const auto& kv : run.sample_error)
    if (kv.second.find("was made with another") != std::string::npos) throw InputError(kv.second);
  run.run_case(static_cast<std::size_t>(task));
  return run.report(1);
}

CampaignReport run_campaign(const Config& base, const std::string& matrix, const std::string& out_dir, int seeds,
                            int workers, const std::function<void(const std::string&)>& log) {
  const auto cases = campaign_matrix(matrix, seeds, base.seed);
  const SchemaMatrix& m = data_schema().matrix(matrix);
  CampaignReport rep = run_cases(base, matrix, cases, out_dir, workers, m.flaw_layout, log);
  if (m.conditions.empty()) {  // a flawed matrix: Table 8
    write_table8(out_dir, cases);
    rep.table8_csv = out_dir + "/table8.csv";
    rep.table8_md = out_dir + "/table8.md";
  } else {  // characterisation: its table and envelopes
    write_characterisation(out_dir, cases);
    rep.table8_csv = out_dir + "/characterisation.csv";
    rep.table8_md = out_dir + "/characterisation.md";
  }
  return rep;
}

nlohmann::ordered_json campaign_json(const CampaignReport& r, const std::string& matrix, double confining_stress) {
  nlohmann::ordered_json j;
  j["matrix"] = matrix;
  j["confinement_mpa"] = confining_stress / 1e6;
  j["cases"] = r.cases;
  j["samples_generated"] = r.samples_generated;
  j["ran"] = r.ran;
  j["skipped"] = r.skipped;
  j["failed"] = r.failed;
  j["wall_seconds"] = r.wall_seconds;
  j["table8_csv"] = r.table8_csv;
  j["table8_md"] = r.table8_md;
  return j;
}

}  // namespace pcc
