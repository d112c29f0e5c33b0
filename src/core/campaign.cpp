// pcc_lab core: campaigns (Table 7 matrix -> Table 8 summary).
#include "pcc_lab/campaign.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "pcc_lab/app.hpp"

namespace fs = std::filesystem;

namespace pcc {

std::string CampaignCase::name() const {
  std::ostringstream os;
  os << solution << "_beta" << static_cast<int>(std::lround(beta_deg)) << "_seed" << seed;
  return os.str();
}

std::vector<CampaignCase> campaign_matrix(const std::string& matrix, int seeds, std::int64_t first_seed) {
  if (matrix != "table7") throw InputError("unknown campaign matrix '" + matrix + "' (table7)");
  if (seeds < 1) throw InputError("campaign: --seeds must be >= 1");
  std::vector<CampaignCase> out;
  for (const char* s : {"air", "pH3", "pH5", "pH7", "distilled_water"})
    for (double b : {45.0, 75.0, 105.0})
      for (int k = 0; k < seeds; ++k) {
        CampaignCase c;
        c.solution = s;
        c.beta_deg = b;
        c.days = std::string(s) == "air" ? 0.0 : 60.0;
        c.seed = first_seed + k;
        out.push_back(c);
      }
  return out;
}

void write_table8(const std::string& out_dir, const std::vector<CampaignCase>& cases) {
  struct Acc {
    std::vector<double> peak, si, n1, coal_ratio, tip_ratio;
    int coalesced = 0, pre_peak = 0, linked = 0, tips_cracked = 0, tips_tensile = 0, first_tensile = 0;
  };
  std::map<std::pair<std::string, int>, Acc> acc;
  std::vector<std::pair<std::string, int>> order;
  std::ofstream det(out_dir + "/table8_details.csv");
  det << "case,solution,beta_deg,seed,peak_axial_stress_mpa,crack_initiation_stress_mpa,n1,first_crack_mode,coalescence,"
         "coalescence_stress_mpa,coalescence_ratio,coalescence_pre_peak,coalescence_stage,bridge_cracks,flaws_linked,"
         "first_tip_crack_stress_mpa,first_tip_crack_mode,tips_first_tensile,early_cracks_at_tips,early_tensile,"
         "early_shear,tensile_cracks,shear_cracks,bond_damage\n";
  for (const auto& c : cases) {
    const std::string jp = out_dir + "/runs/" + c.name() + ".json";
    std::ifstream f(jp);
    if (!f) continue;
    nlohmann::json j;
    try {
      f >> j;
    } catch (...) {
      continue;
    }
    auto key = std::make_pair(c.solution, static_cast<int>(std::lround(c.beta_deg)));
    if (!acc.count(key)) order.push_back(key);
    Acc& a = acc[key];
    const double peak = j.value("peak_axial_stress_mpa", std::nan(""));
    const double si = j["crack_initiation_stress_mpa"].is_number() ? j["crack_initiation_stress_mpa"].get<double>() : std::nan("");
    const double n1 = j.contains("n1") && j["n1"].is_number() ? j["n1"].get<double>() : si / peak;
    a.peak.push_back(peak);
    a.si.push_back(si);
    a.n1.push_back(n1);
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
    det << c.name() << "," << c.solution << "," << key.second << "," << c.seed << "," << peak << "," << si << "," << n1 << ","
        << str("first_crack_mode") << "," << (co ? 1 : 0) << "," << num("coalescence_stress_mpa") << ","
        << num("coalescence_ratio") << "," << (pre ? 1 : 0) << "," << str("coalescence_stage") << ","
        << j.value("bridge_cracks", 0) << "," << (j.value("flaws_linked", false) ? 1 : 0) << ","
        << num("first_tip_crack_stress_mpa") << "," << str("first_tip_crack_mode") << "," << j.value("tips_first_tensile", 0)
        << "," << j.value("early_cracks_at_tips", 0) << "," << j.value("early_tensile", 0) << "," << j.value("early_shear", 0)
        << "," << j.value("tensile_cracks", 0) << "," << j.value("shear_cracks", 0) << "," << j.value("bond_damage", 0.0) << "\n";
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    int n = 0;
    for (double x : v)
      if (std::isfinite(x)) { s += x; ++n; }
    return n ? s / n : std::nan("");
  };
  auto stdev = [&](const std::vector<double>& v) {
    const double m = mean(v);
    double s = 0;
    int n = 0;
    for (double x : v)
      if (std::isfinite(x)) { s += (x - m) * (x - m); ++n; }
    return n > 1 ? std::sqrt(s / (n - 1)) : 0.0;
  };
  std::ofstream csv(out_dir + "/table8.csv"), md(out_dir + "/table8.md");
  csv << "solution,beta_deg,runs,peak_mean_mpa,peak_std_mpa,sigma_i_mean_mpa,n1_mean\n";
  md << "| solution | beta (deg) | runs | peak mean (MPa) | peak std (MPa) | sigma_i mean (MPa) | n1 mean "
        "| bridge coalesced (pre-peak) | coalescence / peak | first tip cracks tensile | first tip crack / peak "
        "| first cracks tensile | flaws linked anywhere |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& k : order) {
    const Acc& a = acc[k];
    char line[512];
    std::snprintf(line, sizeof line, "%s,%d,%zu,%.2f,%.2f,%.2f,%.3f\n", k.first.c_str(), k.second, a.peak.size(), mean(a.peak),
                  stdev(a.peak), mean(a.si), mean(a.n1));
    csv << line;
    const double cr = mean(a.coal_ratio);
    char crs[32];
    if (std::isfinite(cr)) std::snprintf(crs, sizeof crs, "%.2f", cr);
    else std::snprintf(crs, sizeof crs, "-");
    std::snprintf(line, sizeof line,
                  "| %s | %d | %zu | %.2f | %.2f | %.2f | %.3f | %d/%zu (%d) | %s | %d/%d | %.2f | %d/%zu | %d/%zu |\n",
                  k.first.c_str(), k.second, a.peak.size(), mean(a.peak), stdev(a.peak), mean(a.si), mean(a.n1), a.coalesced,
                  a.peak.size(), a.pre_peak, crs, a.tips_tensile, a.tips_cracked, mean(a.tip_ratio), a.first_tensile,
                  a.peak.size(), a.linked, a.peak.size());
    md << line;
  }
}

CampaignReport run_campaign(const Config& base, const std::string& matrix, const std::string& out_dir, int seeds,
                            int workers, const std::function<void(const std::string&)>& log) {
  const auto t0 = std::chrono::steady_clock::now();
  auto cases = campaign_matrix(matrix, seeds, base.seed);
  fs::create_directories(out_dir + "/runs");
  CampaignReport rep;
  rep.cases = static_cast<int>(cases.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> ran{0}, skipped{0}, failed{0};
  std::mutex log_mx;
  auto say = [&](const std::string& m) {
    std::lock_guard<std::mutex> l(log_mx);
    if (log) log(m);
  };
  auto worker = [&]() {
    for (;;) {
      const std::size_t k = next++;
      if (k >= cases.size()) return;
      const auto& c = cases[k];
      const std::string stem = out_dir + "/runs/" + c.name();
      if (fs::exists(stem + ".json")) {  // resumable: a finished case has its JSON (written last)
        ++skipped;
        say("skip " + c.name() + " (done)");
        continue;
      }
      try {
        BiaxialJob job;
        job.config = base;
        job.config.seed = c.seed;
        job.config.simulation.threads = 1;
        job.config.output.progress = false;
        job.config.corrosion.solution = c.solution;
        job.config.corrosion.days = c.days;
        std::ostringstream lay;
        lay << "two_flaw_beta" << static_cast<int>(std::lround(c.beta_deg));
        job.flaw_layout = lay.str();
        job.result_file = stem + ".h5";
        auto j = run_biaxial_job(job);
        j["case"] = c.name();
        j["beta_deg"] = c.beta_deg;
        std::ofstream f(stem + ".json.tmp");
        f << j.dump() << "\n";
        f.close();
        fs::rename(stem + ".json.tmp", stem + ".json");
        ++ran;
        std::ostringstream os;
        os << "done " << c.name() << ": peak " << j["peak_axial_stress_mpa"].get<double>() << " MPa, n1 "
           << (j["n1"].is_number() ? j["n1"].get<double>() : std::nan("")) << " (" << (k + 1) << "/" << cases.size() << ")";
        say(os.str());
      } catch (const std::exception& e) {
        ++failed;
        say("FAILED " + c.name() + ": " + e.what());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < std::max(1, workers); ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  write_table8(out_dir, cases);
  rep.ran = ran;
  rep.skipped = skipped;
  rep.failed = failed;
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep.table8_csv = out_dir + "/table8.csv";
  rep.table8_md = out_dir + "/table8.md";
  return rep;
}

}  // namespace pcc
