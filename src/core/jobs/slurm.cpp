// pcc_lab core: campaigns on a Slurm cluster (slurm.hpp).
#include "pcc_lab/jobs/slurm.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pcc_lab/base/config.hpp"

namespace fs = std::filesystem;

namespace pcc {

std::string shell_quote(const std::string& s, const std::string& what) {
  for (unsigned char ch : s)
    if (ch < 0x20 || ch == 0x7f) throw InputError(what + ": control characters are not allowed (in '" + s + "')");
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

namespace {

/// Run a program with an argument vector (no shell), its stdout returned; throws InputError on failure.
std::string run_program(const std::vector<std::string>& argv) {
  int out[2];
  if (::pipe(out) != 0) throw InputError("slurm: pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError("slurm: fork failed");
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::close(out[0]);
    ::close(out[1]);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execvp(a[0], a.data());
    std::fprintf(stderr, "%s: %s\n", a[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(out[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  ::close(out[0]);
  int st = 0;
  ::waitpid(pid, &st, 0);
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    std::string cmd;
    for (const auto& s : argv) cmd += (cmd.empty() ? "" : " ") + s;
    throw InputError("slurm: '" + cmd + "' failed (exit " + std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) +
                     (WIFEXITED(st) && WEXITSTATUS(st) == 127 ? ": not found; is Slurm installed (slurm-wlm)?" : "") + ")");
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

/// "0-4,7,9-10" from sorted indices.
std::string array_spec(const std::vector<int>& idx) {
  std::ostringstream os;
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && idx[j + 1] == idx[j] + 1) ++j;
    os << (i ? "," : "") << idx[i];
    if (j > i) os << "-" << idx[j];
    i = j + 1;
  }
  return os.str();
}

/// A finished case: its JSON exists with a peak (the campaign's own resume test repeats the config check).
bool case_done(const std::string& json_path) {
  std::ifstream f(json_path);
  if (!f) return false;
  try {
    nlohmann::json j;
    f >> j;
    return j.is_object() && j.contains("peak_axial_stress_mpa");
  } catch (...) {
    return false;
  }
}

void write_file(const std::string& path, const std::string& text, bool executable) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) throw InputError("slurm: cannot write " + path);
  }
  fs::rename(tmp, path);
  if (executable) fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
}

std::string sbatch_header(const std::string& name, const std::string& logs, int cpus, const std::vector<std::string>& options) {
  std::ostringstream os;
  os << "#!/bin/bash\n"
     << "#SBATCH --job-name=" << name << "\n"
     << "#SBATCH --cpus-per-task=" << cpus << "\n"
     << "#SBATCH --output=" << logs << "\n";
  for (const auto& o : options) os << "#SBATCH " << o << "\n";
  return os.str();
}

}  // namespace

SlurmPlan write_slurm_campaign(const Config& base, const SlurmRequest& rq) {
  const std::string out = fs::absolute(rq.out_dir).lexically_normal().string();
  const std::string cli = fs::absolute(rq.cli).lexically_normal().string();
  for (const auto& o : rq.sbatch_options) {
    shell_quote(o, "--sbatch-option");  // control characters (a newline would start a new script line)
    if (o.rfind("-", 0) != 0)
      throw InputError("--sbatch-option: an sbatch option starting with '-' (e.g. --partition=short), got '" + o + "'");
    // set by pcc_lab: the pending tasks, slurm/logs, the CPUs of a task's threads (long and short forms)
    for (const char* own : {"--array", "--output", "--cpus-per-task", "-a", "-o", "-c"})
      if (o == own || o.rfind(std::string(own) + (own[1] == '-' ? "=" : ""), 0) == 0)
        throw InputError("--sbatch-option: " + o + " is set by pcc_lab (--array: the pending tasks; --output: slurm/logs; "
                         "--cpus-per-task: campaign --threads)");
  }
  if (rq.threads < 1 || rq.threads > 1024)
    throw InputError("campaign --slurm --threads: threads per task in [1, 1024], got " + std::to_string(rq.threads));
  const auto cases = campaign_matrix(rq.matrix, rq.seeds, base.seed);
  SlurmPlan p;
  p.folder = out + "/slurm";
  fs::create_directories(p.folder + "/logs");
  fs::create_directories(out + "/runs");
  p.config_file = p.folder + "/config.yaml";
  p.cases_file = p.folder + "/cases.txt";
  p.cases_script = p.folder + "/cases.sbatch";
  p.summary_script = p.folder + "/summary.sbatch";
  p.submit_script = p.folder + "/submit.sh";
  p.cases = static_cast<int>(cases.size());
  // the tasks load this config: the campaign's effective one (seed = the first seed)
  write_file(p.config_file, "# pcc_lab campaign " + rq.matrix + ": the config every task of the Slurm array loads\n" + base.to_yaml(), false);
  std::ostringstream names;
  std::vector<int> pending;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    names << k << " " << cases[k].name() << "\n";
    if (!case_done(out + "/runs/" + cases[k].name() + ".json")) pending.push_back(static_cast<int>(k));
  }
  write_file(p.cases_file, names.str(), false);
  p.pending = static_cast<int>(pending.size());
  p.array = array_spec(pending);
  std::ostringstream conf;
  conf.precision(17);
  conf << base.test.confining_stress;
  const std::string common = " campaign --matrix " + shell_quote(rq.matrix, "--matrix") + " --out " + shell_quote(out, "--out") +
                             " --config " + shell_quote(p.config_file, "--config") + " --seeds " + std::to_string(rq.seeds) +
                             " --confining-stress " + conf.str() + " --threads " + std::to_string(rq.threads) + " --quiet";
  const std::string q_cli = shell_quote(cli, "pcc_lab binary");
  std::string cs = sbatch_header("pcc_" + rq.matrix, p.folder + "/logs/case_%A_%a.out", rq.threads, rq.sbatch_options);
  cs += "#SBATCH --array=" + (p.array.empty() ? std::string("0") : p.array) + "\n";
  cs += "# one run of the matrix per task (slurm/cases.txt: index and case); a done run is skipped, so resubmitting\n"
        "# the array (or `pcc_lab campaign ... --slurm` again, which lists only the pending tasks) resumes it\n"
        "set -euo pipefail\n"
        "exec " + q_cli + common + " --task \"$SLURM_ARRAY_TASK_ID\"\n";
  write_file(p.cases_script, cs, false);
  std::string ss = sbatch_header("pcc_" + rq.matrix + "_summary", p.folder + "/logs/summary_%j.out", 1, rq.sbatch_options);
  ss += "# the tables from the run JSONs present (after the array: afterany)\nset -euo pipefail\nexec " + q_cli + common +
        " --summary-only\n";
  write_file(p.summary_script, ss, false);
  std::string sub = "#!/bin/bash\n# submit the pending tasks of the array, then the summary after them\nset -euo pipefail\n"
                    "cd " + shell_quote(p.folder, "--out") + "\n"
                    "array=$(sbatch --parsable cases.sbatch)\n"
                    "sbatch --parsable --dependency=afterany:\"${array%%;*}\" summary.sbatch\n";
  write_file(p.submit_script, sub, true);
  if (rq.submit && p.pending > 0) {
    p.array_job_id = run_program({"sbatch", "--parsable", p.cases_script});
    const std::string id = p.array_job_id.substr(0, p.array_job_id.find(';'));
    p.summary_job_id = run_program({"sbatch", "--parsable", "--dependency=afterany:" + id, p.summary_script});
  } else if (rq.submit) {  // nothing left to run: the summary alone
    p.summary_job_id = run_program({"sbatch", "--parsable", p.summary_script});
  }
  return p;
}

nlohmann::ordered_json slurm_json(const SlurmPlan& p) {
  nlohmann::ordered_json j;
  j["slurm_folder"] = p.folder;
  j["cases"] = p.cases;
  j["pending"] = p.pending;
  j["array"] = p.array;
  j["cases_script"] = p.cases_script;
  j["summary_script"] = p.summary_script;
  j["submit_script"] = p.submit_script;
  j["config_file"] = p.config_file;
  j["array_job_id"] = p.array_job_id.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(p.array_job_id);
  j["summary_job_id"] = p.summary_job_id.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(p.summary_job_id);
  return j;
}

}  // namespace pcc
