// Campaigns on a Slurm cluster (jobs/slurm.hpp, issue 29): what the job array's scripts say, and which
// sbatch options pcc_lab refuses because it sets them itself. No Slurm needed: nothing is submitted here
// (test/slurm_campaign.sh runs a matrix through a one-node cluster).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/jobs/app.hpp"
#include "pcc_lab/jobs/slurm.hpp"

using namespace pcc;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

SlurmRequest request(const std::string& name) {
  SlurmRequest rq;
  rq.matrix = "table7";
  rq.out_dir = testing::TempDir() + "/pcc_slurm_" + name;
  std::filesystem::remove_all(rq.out_dir);
  rq.seeds = 5;
  rq.cli = "/opt/pcc/bin/pcc_lab";
  return rq;
}

}  // namespace

TEST(Slurm, TheArrayRunsEachTaskOnItsThreadsAndCpus) {
  SlurmRequest rq = request("threads");
  rq.threads = 2;
  rq.sbatch_options = {"--partition=short", "--time=02:00:00"};
  const SlurmPlan p = write_slurm_campaign(default_config(), rq);
  EXPECT_EQ(p.cases, 75);
  EXPECT_EQ(p.pending, 75);
  EXPECT_EQ(p.array, "0-74");
  const std::string cs = read_text(p.cases_script);
  EXPECT_NE(cs.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << cs;
  EXPECT_NE(cs.find(" --threads 2 "), std::string::npos) << cs;
  EXPECT_NE(cs.find("#SBATCH --partition=short\n"), std::string::npos);
  EXPECT_NE(cs.find("#SBATCH --time=02:00:00\n"), std::string::npos);
  EXPECT_NE(cs.find("#SBATCH --array=0-74\n"), std::string::npos);
  EXPECT_NE(cs.find("exec '/opt/pcc/bin/pcc_lab' campaign --matrix 'table7'"), std::string::npos) << cs;
  // the summary job reads JSONs: one CPU
  EXPECT_NE(read_text(p.summary_script).find("#SBATCH --cpus-per-task=1\n"), std::string::npos);
  // the seed varies fastest: tasks 0-4 are the five seeds' first runs (docs/cli.md, NFSv3 without locks)
  const std::string names = read_text(p.cases_file);
  EXPECT_EQ(names.rfind("0 air_beta45_seed1\n1 air_beta45_seed2\n", 0), 0u) << names;
  EXPECT_NE(names.find("\n4 air_beta45_seed5\n5 air_beta75_seed1\n"), std::string::npos);
  std::filesystem::remove_all(rq.out_dir);
}

TEST(Slurm, OneThreadPerTaskUnlessGiven) {
  SlurmRequest rq = request("default");
  const SlurmPlan p = write_slurm_campaign(default_config(), rq);
  const std::string cs = read_text(p.cases_script);
  EXPECT_NE(cs.find("#SBATCH --cpus-per-task=1\n"), std::string::npos);
  EXPECT_NE(cs.find(" --threads 1 "), std::string::npos);
  std::filesystem::remove_all(rq.out_dir);
}

TEST(Slurm, OptionsThatPccLabSetsAreRefused) {
  for (const char* o : {"--array=0-4", "--array", "-a0-4", "--output=x.out", "-o", "-ox.out", "--cpus-per-task=4",
                        "-c4", "partition=short", "--time=1\nrm -rf /"}) {
    SlurmRequest rq = request("refused");
    rq.sbatch_options = {o};
    EXPECT_THROW(write_slurm_campaign(default_config(), rq), InputError) << o;
  }
  SlurmRequest rq = request("zero_threads");
  rq.threads = 0;
  EXPECT_THROW(write_slurm_campaign(default_config(), rq), InputError);
  // options that only share a first letter stay allowed
  rq = request("allowed");
  rq.sbatch_options = {"--account=rock", "--open-mode=append", "-C avx512", "--constraint=avx2"};
  EXPECT_NO_THROW(write_slurm_campaign(default_config(), rq));
  std::filesystem::remove_all(rq.out_dir);
}
