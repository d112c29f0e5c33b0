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
    std::vector<double> peak, si, n1;
    int coalesced = 0, tips = 0, early = 0, tensile = 0, shear = 0;
  };
  std::map<std::pair<std::string, int>, Acc> acc;
  std::vector<std::pair<std::string, int>> order;
  std::ofstream det(out_dir + "/table8_details.csv");
  det << "case,solution,beta_deg,seed,peak_axial_stress_mpa,crack_initiation_stress_mpa,n1,coalescence,"
         "coalescence_stress_mpa,early_cracks_at_tips,early_tensile,early_shear,tensile_cracks,shear_cracks,bond_damage\n";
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
    const bool co = j.value("coalescence", false);
    a.coalesced += co;
    det << c.name() << "," << c.solution << "," << key.second << "," << c.seed << "," << peak << "," << si << "," << n1 << ","
        << (co ? 1 : 0) << "," << (j["coalescence_stress_mpa"].is_number() ? j["coalescence_stress_mpa"].get<double>() : std::nan(""))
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
  md << "| solution | beta (deg) | runs | peak mean (MPa) | peak std (MPa) | sigma_i mean (MPa) | n1 mean | coalesced runs |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& k : order) {
    const Acc& a = acc[k];
    char line[512];
    std::snprintf(line, sizeof line, "%s,%d,%zu,%.2f,%.2f,%.2f,%.3f\n", k.first.c_str(), k.second, a.peak.size(), mean(a.peak),
                  stdev(a.peak), mean(a.si), mean(a.n1));
    csv << line;
    std::snprintf(line, sizeof line, "| %s | %d | %zu | %.2f | %.2f | %.2f | %.3f | %d/%zu |\n", k.first.c_str(), k.second,
                  a.peak.size(), mean(a.peak), stdev(a.peak), mean(a.si), mean(a.n1), a.coalesced, a.peak.size());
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
