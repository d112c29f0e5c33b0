// pcc_lab core: campaigns on a Slurm cluster (issue 29). `pcc_lab campaign ... --slurm` writes a job array,
// one task per run, each task `pcc_lab campaign ... --task K`: the same run JSON the local campaign writes
// (run_campaign_task), so resume (a task whose JSON is done skips) and the summary tables work unchanged on
// the collected JSONs; a seed's sample is made once, by the first task that needs it, under a file lock
// (the others wait and reuse it). A summary job (afterany the array) writes the tables. `--submit` submits
// both with sbatch (argument vectors, never a shell line). Slurm: https://slurm.schedmd.com/job_array.html.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/jobs/campaign.hpp"

namespace pcc {

struct SlurmRequest {
  std::string matrix, out_dir;
  int seeds = 5;
  std::vector<std::string> sbatch_options;  ///< extra #SBATCH lines, e.g. "--partition=short", "--time=02:00:00"
  std::string cli;                          ///< the pcc_lab binary the tasks run (absolute; on a shared file system)
  bool submit = false;
  int threads = 1;  ///< threads per task: `--threads T` and `#SBATCH --cpus-per-task=T` (>= 1)
};

struct SlurmPlan {
  std::string folder;           ///< out_dir/slurm
  std::string cases_script, summary_script, submit_script, config_file, cases_file;
  int cases = 0, pending = 0;   ///< tasks in the matrix, tasks not done yet (in the array)
  std::string array;            ///< the --array spec of the pending tasks ("0-14", "3,7,12"; empty: none)
  std::string array_job_id, summary_job_id;  ///< when submitted
};

/// Write the job array for `base` (its config, as the tasks will load it) and, if asked, submit it.
/// Throws InputError for control characters in a path or option, a bad option, sbatch missing or failing.
SlurmPlan write_slurm_campaign(const Config& base, const SlurmRequest& rq);
nlohmann::ordered_json slurm_json(const SlurmPlan& p);

/// One task of a campaign (a Slurm array task): case `task` of the matrix (0-based, the order of
/// campaign_matrix and of slurm/cases.txt), its seed's sample made first if missing (file-locked).
CampaignReport run_campaign_task(const Config& base, const std::string& matrix, const std::string& out_dir, int seeds, int task,
                                 const std::function<void(const std::string&)>& log = {});

/// A POSIX shell word for `s` (single-quoted); throws InputError naming `what` for control characters.
std::string shell_quote(const std::string& s, const std::string& what);

}  // namespace pcc
