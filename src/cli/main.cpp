// pcc_lab command-line interface: a thin adapter over the core library. commands() is the command table
// (name, options, handler); each handler checks its arguments, calls the jobs layer (jobs/*.hpp) and hands back
// the JSON that layer built (printed as the last stdout line) or text (config, keys) and the exit code.
// pcc_lab --help (kUsage) lists the commands; docs and README name the same.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "pcc_lab/base/progress.hpp"
#include "pcc_lab/jobs/app.hpp"
#include "pcc_lab/jobs/lab.hpp"
#include "pcc_lab/jobs/bench.hpp"
#include "pcc_lab/jobs/calibrate.hpp"
#include "pcc_lab/jobs/campaign.hpp"
#include "pcc_lab/jobs/characterisation.hpp"
#include "pcc_lab/pcc/front.hpp"
#include "pcc_lab/jobs/slurm.hpp"
#include "pcc_lab/pcc/corrosion.hpp"
#include "pcc_lab/lab/crack_analysis.hpp"
#include "pcc_lab/lab/flaws.hpp"
#include "pcc_lab/lab/specimen.hpp"
#include "pcc_lab/pcc/nmr.hpp"
#include "pcc_lab/io/hdf5_io.hpp"
#include "pcc_lab/pcc/probe.hpp"
#include <fstream>
#include <sstream>
#include "pcc_lab/base/config.hpp"
#include "pcc_lab/engine/simulation.hpp"
#include "pcc_lab/base/version.hpp"

using nlohmann::ordered_json;

namespace {

const char* kUsage =
    "pcc_lab " "%s" " - parallel-bonded chemical corrosion (PCC) virtual rock lab\n"
    "usage:\n"
    "  pcc_lab biaxial [--config FILE] [--set key=value]... [--seed N] [--sample SAMPLE.h5]\n"
    "                  [--out RESULT.h5] [--threads N] [--quiet]\n"
    "      genesis (or a saved sample), confinement, strain-controlled axial loading to failure\n"
    "                  [--solution NAME --days D]   corrode first (air, pH3, pH5, pH7, distilled_water, custom)\n"
    "                  [--flaws LAYOUT]             open flaws first (two_flaw_beta45, three_flaw_beta75, ...)\n"
    "                  [--checkpoint FILE.h5 --checkpoint-every N]  full state every N cycles of the test\n"
    "  pcc_lab biaxial --resume FILE.h5 [--out RESULT.h5] [--threads N] [--quiet]\n"
    "      continue a checkpointed test: the same result, bit for bit, as the run never interrupted\n"
    "  pcc_lab ucs|brazilian|tension [--config FILE] [--set key=value]... [--seed N] [--sample SAMPLE.h5]\n"
    "                  [--solution NAME --days D] [--flaws LAYOUT (not brazilian)] [--out RESULT.h5]\n"
    "      the rock lab's standard tests (test.type): uniaxial compression (ISRM 1979), the Brazilian disc\n"
    "      (sample.diameter, sigma_t = 2P/(pi D t), ISRM 1978), direct tension by rigid grips (ISRM 1978)\n"
    "  pcc_lab envelope [--confinements 0,5,10,20,30] [--seeds N] [--solution NAME --days D] --out DIR\n"
    "                  [--workers W]\n"
    "      the triaxial series (MPa; 0 is the ucs), resumable; Mohr-Coulomb and Hoek-Brown fits with the seed\n"
    "      scatter: DIR/envelope.json, DIR/envelope_points.csv\n"
    "  pcc_lab creep --stress-ratio R [--solution NAME] [--max-days D] [--peak-mpa P] [--sample S.h5] [--out R.h5]\n"
    "      stress-corrosion creep (PSC, Potyondy 2007): R x the peak deviatoric stress held at test.confining_stress\n"
    "      in simulated time, chemical steps and mechanical equilibria; strain-time, bond breaks, time_to_failure_days\n"
    "  pcc_lab front-fit [--solution NAME]   the corrosion front's D and lambda fitted to Eq. 9 (JSON)\n"
    "  pcc_lab genesis [--config FILE] [--set key=value]... [--seed N] --out SAMPLE.h5\n"
    "      build a bonded sample and save it for reuse (--sample)\n"
    "  pcc_lab corrode [--sample SAMPLE.h5] --solution NAME --days D --out CORRODED.h5 [--set ...]\n"
    "      chemical corrosion of the bonds (Eq. 7-10, Table 6 kinetics), saved as a sample\n"
    "  pcc_lab calibrate [--config FILE] [--set ...] [--seeds N] [--max-iter N] [--tolerance 0.03]\n"
    "                  [--workers N] [--out CALIBRATED.yaml]   (N seeds at a time; --out rewritten every iteration)\n"
    "                  [--base-measured PEAK_MPA,E_GPA,NU]   the base config's 5-seed means, already measured\n"
    "      search E*, Ebar, kn/ks and bond strengths to match Table 4 (exit 4 if not converged)\n"
    "  pcc_lab inverse (--targets FILE.csv | --forward-check) [--seeds N] [--config FILE] [--set ...]\n"
    "      paper's inverse analysis: D_p per (solution, days) from target peaks, then Eq. 9 fit\n"
    "  pcc_lab campaign --matrix characterisation --out DIR [--seeds 3] [--workers 2]: UCS, Brazilian, direct\n"
    "      tension and the envelope (5-30 MPa) of air and the solutions at 60 d, pH3 at 20/40 d -> characterisation.csv\n"
    "  pcc_lab campaign --matrix table7 --out DIR [--seeds 5] [--workers 2] [--threads T] [--confining-stress PA] [--config FILE] [--set ...]\n"
    "      the paper's Table 7 flawed-sample matrix -> DIR/table8.csv, table8.md (resumable); one virgin sample\n"
    "      per seed (DIR/samples/seed_N.h5); --confining-stress: in Pa (default 0: uniaxial, docs/model.md; --confinement: deprecated alias);\n"
    "      --summary-only [--runs RUNS]: the tables from the run JSONs already in DIR/runs (or RUNS: any folder of run\n"
    "      JSONs, e.g. the ROS campaign's), nothing run\n"
    "      --slurm [--submit] [--sbatch-option OPT]... [--threads T]: a Slurm job array under DIR/slurm (one task per run\n"
    "      on T threads and T CPUs, 1 unless given,\n"
    "      `--task K`), and a summary job after it; --submit submits both (docs/cli.md \"Campaigns on a cluster\")\n"
    "  pcc_lab cracks --result RESULT.h5 [--tip-distance M] [--link-distance M] [--bridge-halfwidth M]\n"
    "                 [--touch-distance M] [--early-cracks N]\n"
    "      re-analyse a stored biaxial result: n1 (Eq. 11), wing cracks per tip, rock-bridge coalescence (JSON)\n"
    "  pcc_lab nmr [--targets TABLE2.csv]          Eq. 1/Eq. 2 fits of the NMR porosity data (JSON)\n"
    "  pcc_lab probe --sample S.h5 [--targets REF.h5] [--out MAP.h5]  virtual NMR probe: porosity, Eq. 1 damage,\n"
    "      pore/T2 histograms, the profile from the exposed faces inwards and the MRI-like damage map (--out: HDF5)\n"
    "  pcc_lab damage --solution NAME [--days D]    D_p(t) of Eq. 9, 0..D days (default 90) (JSON)\n"
    "  pcc_lab bench --case DIR [--threads N] [--steps N] [--tile K] [--backend auto|scalar|avx2|avx512]\n"
    "                [--order rows|hilbert]\n"
    "      time the shared peer case (packing.txt, bonds.txt, walls.in), or K x K copies of it (JSON: ns per\n"
    "      particle-step, peak_rss_mb)\n"
    "  pcc_lab config [--config FILE] [--set key=value]...   effective configuration as commented YAML\n"
    "  pcc_lab keys                                           every config key: unit, default, meaning\n"
    "  pcc_lab check [--config FILE] [--set ...] [--solution NAME --days D] [--flaws LAYOUT]\n"
    "      check a test's inputs without running it (the load frame does, before genesis): exit 0 and JSON, or 2\n"
    "pcc_lab COMMAND --help lists the options of one command (an option a command does not take is an error).\n"
    "Without --config the shipped config/default.yaml (the calibrated limestone) is used.\n"
    "Before a run its cost is estimated: a sample above simulation.max_memory or a test above\n"
    "simulation.max_cycles is refused with both numbers; --force lifts both limits.\n"
    "Exit codes: 0 ok, 1 internal or write error (full disk), 2 bad input, 3 numerical blow-up, 4 calibration or\n"
    "inverse analysis not converged.\n";

struct Args {
  std::string cmd, config, out, sample, case_dir, solution, days, targets, flaws, matrix = "table7";
  int workers = 2;
  int tile = 1;  // bench: K x K copies of the case
  std::string backend;  // bench: simulation.backend
  std::string order = "rows";  // bench: the particle order (spatial curve)
  std::string checkpoint, resume;  // biaxial: checkpoint file, checkpoint to resume
  long long checkpoint_every = 0;
  bool has_workers = false;
  std::string base_measured;  // calibrate: "PEAK_MPA,E_GPA,NU" of the base config, already measured
  int seeds = 3, max_iter = 8;
  double tolerance = 0.03;  // calibrate: relative tolerance on peak and E, absolute on nu
  bool has_seeds = false;
  double confinement = -1;  // campaign: confining stress [Pa] (< 0: the matrix default)
  bool has_confinement = false;
  bool summary_only = false;  // campaign: tables from the run JSONs present, no run
  bool slurm = false, submit = false;    // campaign: a Slurm job array instead of running; submit it
  std::vector<std::string> sbatch_options;
  long long task = -1;                   // campaign: one case of the matrix (a Slurm array task)
  bool forward_check = false;
  std::vector<std::string> sets;
  bool has_seed = false, quiet = false, force = false;
  long long seed = 0;
  int threads = -1;
  long long steps = 20000;
  std::string result;                 // cracks: the result file
  std::string runs;                   // campaign --summary-only: a folder of run JSONs
  std::vector<double> confinements;   // envelope: the series' confining stresses [Pa] (given in MPa)
  pcc::CrackAnalysisParams crack;     // cracks: analysis distances [m] (0: defaults)
  std::string stress_ratio, max_days;  // creep: creep.stress_ratio, creep.max_days
  double peak_mpa = 0;                 // creep: the reference peak (0: measured)
};

double to_double(const std::string& flag, const std::string& v) {
  try {
    size_t pos = 0;
    double x = std::stod(v, &pos);
    if (pos != v.size() || !std::isfinite(x)) throw 0;
    return x;
  } catch (...) {
    throw pcc::InputError(flag + " expects a number, got '" + v + "'");
  }
}

long long to_int(const std::string& flag, const std::string& v) {
  try {
    size_t pos = 0;
    long long x = std::stoll(v, &pos);
    if (pos != v.size()) throw 0;
    return x;
  } catch (...) {
    throw pcc::InputError(flag + " expects an integer, got '" + v + "'");
  }
}

/// An integer flag within [lo, hi] (no silent wrap to int, no ignored negative values).
int to_int_in(const std::string& flag, const std::string& v, long long lo, long long hi) {
  const long long x = to_int(flag, v);
  if (x < lo || x > hi)
    throw pcc::InputError(flag + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v);
  return static_cast<int>(x);
}

/// The options each command takes (CLI11: per-command help, an option a command does not take is an error
/// naming it, `--opt value` and `--opt=value`). Values are kept as text and converted below with the
/// range checks and messages of the project (no silent wrap, the field named).
struct OptionSpec {
  const char* name;
  const char* help;
  bool flag;
};

const std::map<std::string, OptionSpec>& option_specs() {
  static const std::map<std::string, OptionSpec> m = {
      {"--config", {"--config", "YAML config file (default: the shipped config/default.yaml)", false}},
      {"--set", {"--set", "config override key=value (repeatable), e.g. --set sample.rmin=0.0004", false}},
      {"--seed", {"--seed", "random seed of the sample (overrides the config's seed)", false}},
      {"--threads", {"--threads", "OpenMP threads, 0 = all cores (results do not depend on it)", false}},
      {"--quiet", {"--quiet", "no progress lines on stderr", true}},
      {"--force", {"--force", "lift simulation.max_cycles and simulation.max_memory; keep a sample that misses a genesis tolerance (genesis.keep_failed)", true}},
      {"--sample", {"--sample", "a saved sample (pcc_lab genesis/corrode --out) instead of a genesis", false}},
      {"--out", {"--out", "output file (campaign: output folder)", false}},
      {"--solution", {"--solution", "corrosive solution: air, pH3, pH5, pH7, distilled_water, custom", false}},
      {"--days", {"--days", "immersion time [d]", false}},
      {"--flaws", {"--flaws", "flaw layout, e.g. two_flaw_beta45, three_flaw_beta75", false}},
      {"--checkpoint", {"--checkpoint", "checkpoint file (full state), rewritten every --checkpoint-every cycles", false}},
      {"--checkpoint-every", {"--checkpoint-every", "cycles between two checkpoints", false}},
      {"--resume", {"--resume", "continue the run of a checkpoint file, bit for bit", false}},
      {"--seeds", {"--seeds", "number of seeds (samples) per case", false}},
      {"--max-iter", {"--max-iter", "calibration iterations at most", false}},
      {"--tolerance", {"--tolerance", "calibration tolerance, relative on peak and E, absolute on nu (0, 0.5)", false}},
      {"--workers", {"--workers", "runs at a time (each on --threads threads: 1 unless given; 0: the cores shared out)", false}},
      {"--base-measured", {"--base-measured", "PEAK_MPA,E_GPA,NU: the base config's 5-seed means, already measured", false}},
      {"--targets", {"--targets", "targets file (inverse: CSV solution,days,peak_mpa; nmr: Table 2 CSV; probe: reference sample)", false}},
      {"--forward-check", {"--forward-check", "inverse: targets made by the forward model itself (round trip)", true}},
      {"--matrix", {"--matrix", "campaign matrix: table7 (flawed samples) or characterisation (the standard tests and envelope of each condition)", false}},
      {"--stress-ratio", {"--stress-ratio", "creep: held deviatoric stress as a fraction of the sample's peak (creep.stress_ratio)", false}},
      {"--peak-mpa", {"--peak-mpa", "creep: the reference peak deviatoric stress in MPa (default: measured on a copy of the sample)", false}},
      {"--max-days", {"--max-days", "creep: end the hold after this simulated time [d] (creep.max_days)", false}},
      {"--confinements", {"--confinements", "envelope: confining stresses of the triaxial series in MPa, comma-separated (0: the ucs), e.g. 0,5,10,20,30", false}},
      {"--confining-stress", {"--confining-stress", "confining stress [Pa] (default: the matrix's, 0 for table7)", false}},
      {"--confinement", {"--confinement", "deprecated alias of --confining-stress (kept for one release)", false}},
      {"--summary-only", {"--summary-only", "campaign: the tables from the run JSONs present, nothing run", true}},
      {"--slurm", {"--slurm", "campaign: write a Slurm job array (one task per run) and a summary job under OUT/slurm instead of running", true}},
      {"--submit", {"--submit", "campaign --slurm: submit the array and the summary job with sbatch", true}},
      {"--sbatch-option", {"--sbatch-option", "campaign --slurm: an extra #SBATCH option, e.g. --partition=short (repeatable)", false}},
      {"--task", {"--task", "campaign: run case K of the matrix only (0-based, OUT/slurm/cases.txt): a Slurm array task", false}},
      {"--runs", {"--runs", "campaign --summary-only: a folder of run JSONs (default OUT/runs; the ROS campaign's output folder)", false}},
      {"--result", {"--result", "a stored biaxial result (pcc_lab biaxial --out, or a data logger file)", false}},
      {"--tip-distance", {"--tip-distance", "[m] crack-to-tip distance of a tip crack (0: 3 mean diameters)", false}},
      {"--link-distance", {"--link-distance", "[m] crack linking distance (0: 1.5 mean diameters)", false}},
      {"--bridge-halfwidth", {"--bridge-halfwidth", "[m] half-width of the rock-bridge band (0: half its length)", false}},
      {"--touch-distance", {"--touch-distance", "[m] distance at which a crack touches a flaw (0: 1 mean diameter)", false}},
      {"--early-cracks", {"--early-cracks", "number of first cracks analysed (mode, tips)", false}},
      {"--case", {"--case", "peer case folder (packing.txt, bonds.txt, walls.in)", false}},
      {"--steps", {"--steps", "cycles to time", false}},
      {"--tile", {"--tile", "K: time K x K copies of the case", false}},
      {"--backend", {"--backend", "engine backend: auto, scalar, avx2, avx512", false}},
      {"--order", {"--order", "particle order: rows (default) or hilbert", false}},
  };
  return m;
}

/// CLI::ParseError other than a help request: the usage error (exit 2) with CLI11's text.
struct UsageError : pcc::InputError {
  using pcc::InputError::InputError;
};

/// What a command hands back: the JSON the jobs layer built (printed as one line), or text; the exit code.
struct Reply {
  ordered_json json;
  std::string text;
  int code = 0;
};
using Handler = Reply (*)(const Args&);
/// The command table: name, the options it takes, its handler (defined below the table's users).
struct Command {
  const char* name;
  std::vector<std::string> options;
  Handler run;
};
const std::vector<Command>& commands();

/// The values of the options given, converted with the project's range checks and messages.
void read_values(Args& a, const std::map<std::string, std::vector<std::string>>& v, const std::map<std::string, bool>& fl) {
  auto given = [&](const char* f) {
    auto it = v.find(f);
    return it != v.end() && !it->second.empty();
  };
  auto value = [&](const char* f) { return v.at(f).back(); };
  auto flag = [&](const char* f) {
    auto it = fl.find(f);
    return it != fl.end() && it->second;
  };
  auto nonempty = [&](const char* f, const char* what) {
    const std::string x = value(f);
    if (x.empty()) throw pcc::InputError(std::string(f) + " needs " + what);
    return x;
  };
  if (given("--config")) a.config = value("--config");
  if (given("--set")) a.sets = v.at("--set");
  if (given("--seed")) { a.seed = to_int("--seed", value("--seed")); a.has_seed = true; }
  if (given("--out")) a.out = value("--out");
  if (given("--sample")) a.sample = value("--sample");
  if (given("--case")) a.case_dir = value("--case");
  if (given("--threads")) a.threads = to_int_in("--threads", value("--threads"), 0, 1024);
  if (given("--steps")) a.steps = to_int("--steps", value("--steps"));
  if (given("--tile")) a.tile = to_int_in("--tile", value("--tile"), 1, 64);
  if (given("--backend")) a.backend = value("--backend");
  if (given("--order")) a.order = value("--order");
  if (a.order != "rows" && a.order != "hilbert") throw pcc::InputError("--order must be rows or hilbert, got '" + a.order + "'");
  if (given("--checkpoint")) a.checkpoint = value("--checkpoint");
  if (given("--checkpoint-every")) a.checkpoint_every = to_int("--checkpoint-every", value("--checkpoint-every"));
  if (given("--resume")) a.resume = value("--resume");
  a.quiet = flag("--quiet");
  a.force = flag("--force");
  a.summary_only = flag("--summary-only");
  a.slurm = flag("--slurm");
  a.submit = flag("--submit");
  if (given("--sbatch-option")) a.sbatch_options = v.at("--sbatch-option");
  if (given("--task")) a.task = to_int_in("--task", value("--task"), 0, 1000000);
  a.forward_check = flag("--forward-check");
  if (given("--solution")) a.solution = nonempty("--solution", "a name (air, pH3, pH5, pH7, distilled_water, custom)");
  if (given("--seeds")) { a.seeds = to_int_in("--seeds", value("--seeds"), 1, 100000); a.has_seeds = true; }
  if (given("--max-iter")) a.max_iter = to_int_in("--max-iter", value("--max-iter"), 1, 1000);
  if (given("--tolerance")) {
    a.tolerance = to_double("--tolerance", value("--tolerance"));
    if (!(a.tolerance > 0 && a.tolerance < 0.5))
      throw pcc::InputError("--tolerance: expected a number in (0, 0.5), got '" + value("--tolerance") + "'");
  }
  if (given("--base-measured")) a.base_measured = value("--base-measured");
  if (given("--targets")) a.targets = value("--targets");
  if (given("--flaws")) a.flaws = nonempty("--flaws", "a layout name (two_flaw_beta45, three_flaw_beta75, ...)");
  if (given("--matrix")) a.matrix = value("--matrix");
  if (given("--confinement")) {  // the deprecated alias (one name for each quantity: the confining stress)
    std::fprintf(stderr, "[pcc_lab] warning: --confinement is deprecated, use --confining-stress\n");
    a.confinement = to_double("--confinement", value("--confinement"));
    a.has_confinement = true;
  }
  if (given("--confining-stress")) {
    a.confinement = to_double("--confining-stress", value("--confining-stress"));
    a.has_confinement = true;
  }
  if (given("--workers")) { a.workers = to_int_in("--workers", value("--workers"), 1, 1024); a.has_workers = true; }
  if (given("--days")) a.days = nonempty("--days", "a number of days");
  if (given("--stress-ratio")) a.stress_ratio = nonempty("--stress-ratio", "a fraction of the peak, e.g. 0.85");
  if (given("--max-days")) a.max_days = nonempty("--max-days", "a number of days");
  if (given("--peak-mpa")) {
    a.peak_mpa = to_double("--peak-mpa", value("--peak-mpa"));
    if (!(a.peak_mpa > 0 && a.peak_mpa < 1e4)) throw pcc::InputError("--peak-mpa must be in (0, 10000) MPa");
  }
  if (given("--result")) a.result = value("--result");
  if (given("--runs")) a.runs = value("--runs");
  if (given("--confinements")) {
    std::stringstream ss(value("--confinements"));
    for (std::string item; std::getline(ss, item, ',');) a.confinements.push_back(to_double("--confinements", item) * 1e6);
    if (a.confinements.empty()) throw pcc::InputError("--confinements expects MPa values, e.g. 0,5,10,20,30");
  }
  if (given("--tip-distance")) a.crack.tip_distance = to_double("--tip-distance", value("--tip-distance"));
  if (given("--link-distance")) a.crack.link_distance = to_double("--link-distance", value("--link-distance"));
  if (given("--bridge-halfwidth")) a.crack.bridge_halfwidth = to_double("--bridge-halfwidth", value("--bridge-halfwidth"));
  if (given("--touch-distance")) a.crack.touch_distance = to_double("--touch-distance", value("--touch-distance"));
  if (given("--early-cracks")) a.crack.early_cracks = to_int_in("--early-cracks", value("--early-cracks"), 1, 100000);
}

/// The output is checked before any work: a run that cannot write its result does not start.
void check_paths(const Args& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!a.out.empty()) {
    const fs::path out(a.out);
    if (a.cmd == "campaign" || a.cmd == "envelope") {
      if (fs::exists(out, ec) && !fs::is_directory(out, ec))
        throw pcc::InputError("--out '" + a.out + "' is a file; campaign --out takes a folder");
    } else {
      if (fs::is_directory(out, ec)) throw pcc::InputError("--out '" + a.out + "' is a folder; give a file name");
      const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
      if (!fs::is_directory(dir, ec))
        throw pcc::InputError("--out '" + a.out + "': the folder '" + dir.string() + "' does not exist");
      if (::access(dir.c_str(), W_OK) != 0)
        throw pcc::InputError("--out '" + a.out + "': the folder '" + dir.string() + "' is not writable");
    }
  }
  if (!a.config.empty() && fs::is_directory(a.config, ec))
    throw pcc::InputError("--config '" + a.config + "' is a folder, not a YAML file");
}

/// The command line through CLI11 (per-command help, an option a command does not take is an error naming
/// it, `--opt value` and `--opt=value`); values are kept as text and converted by read_values.
Args parse(int argc, char** argv) {
  std::string names;
  bool known = false;
  for (const auto& c : commands()) {
    names += (names.empty() ? "" : ", ") + std::string(c.name);
    known = known || (argc >= 2 && c.name == std::string(argv[1]));
  }
  if (argc < 2) throw pcc::InputError("missing command (" + names + ")");
  if (!known) throw pcc::InputError("unknown command '" + std::string(argv[1]) + "' (" + names + "; pcc_lab --help)");
  CLI::App app{"pcc_lab: parallel-bonded chemical corrosion (PCC) virtual rock lab", "pcc_lab"};
  app.require_subcommand(1);
  app.allow_windows_style_options(false);
  std::map<std::string, std::map<std::string, std::vector<std::string>>> raw;  // command -> option -> values
  std::map<std::string, std::map<std::string, bool>> flags;
  for (const auto& c : commands()) {
    CLI::App* sc = app.add_subcommand(c.name, std::string("pcc_lab ") + c.name + " (pcc_lab --help: every command)");
    for (const auto& o : c.options) {
      const OptionSpec& spec = option_specs().at(o);
      if (spec.flag) {
        sc->add_flag(o, flags[c.name][o], spec.help);
        continue;
      }
      auto* opt = sc->add_option(o, raw[c.name][o], spec.help)->expected(1)->allow_extra_args(false);
      opt->multi_option_policy(o == "--set" || o == "--sbatch-option" ? CLI::MultiOptionPolicy::TakeAll : CLI::MultiOptionPolicy::TakeLast);
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    for (auto* sc : app.get_subcommands()) std::cout << sc->help();
    if (app.get_subcommands().empty()) std::cout << app.help();
    throw CLI::Success();
  } catch (const CLI::Success&) {
    throw;
  } catch (const CLI::ParseError& e) {
    throw UsageError(std::string(e.what()) + " (pcc_lab " + (argc > 1 ? std::string(argv[1]) + " " : "") + "--help)");
  }
  Args a;
  a.cmd = app.get_subcommands().front()->get_name();
  read_values(a, raw[a.cmd], flags[a.cmd]);
  check_paths(a);
  return a;
}

pcc::Config load_config(const Args& a) {
  pcc::Config c = a.config.empty() ? pcc::default_config() : pcc::Config::from_file(a.config);
  for (const auto& s : a.sets) c.set(s);
  if (a.has_seed) c.seed = a.seed;
  if (a.threads >= 0) c.simulation.threads = a.threads;
  if (a.quiet) c.output.progress = false;
  if (a.force) {  // the user takes the cost: no limit on a test's cycles or a sample's memory
    c.simulation.max_cycles = 0;
    c.simulation.max_memory = 0;
    c.genesis.keep_failed = true;  // and a sample that misses a genesis tolerance is kept, converged: false
  }
  {  // more threads than cores only slows a run down (results do not depend on the count)
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (c.simulation.threads > 4 * cores) {
      std::fprintf(stderr, "[pcc_lab] warning: %d threads on %d cores: using %d (results do not depend on it)\n",
                   c.simulation.threads, cores, cores);
      c.simulation.threads = cores;
    }
  }
  if (!a.solution.empty()) c.set("corrosion.solution", a.solution);
  if (!a.days.empty()) c.set("corrosion.days", a.days);
  if (!a.stress_ratio.empty()) c.set("creep.stress_ratio", a.stress_ratio);
  if (!a.max_days.empty()) c.set("creep.max_days", a.max_days);
  c.validate();
  pcc::refuse_ignored_sample_keys(a.sample, c, a.sets, a.has_seed);
  return c;
}

/// Throttled progress line on stderr.
pcc::AppProgress make_progress(const pcc::Config& c) {
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  const double every = c.output.progress_seconds;
  const bool on = c.output.progress;
  auto clk = std::make_shared<pcc::ProgressClock>();
  return [last, every, on, clk](const pcc::AppStatus& s) {
    if (!on) return;
    clk->update(s.phase, s.fraction);
    auto now = std::chrono::steady_clock::now();
    if (!s.force && std::chrono::duration<double>(now - *last).count() < every) return;
    *last = now;
    // elapsed since the start, and the phase's ETA from its pace (the loading's fraction: Lab::loading_fraction)
    char eta[48] = "";
    if (clk->eta() >= 0) std::snprintf(eta, sizeof eta, ", ETA %.0f s", clk->eta());
    std::fprintf(stderr, "[pcc_lab] %-10s %5.1f%%  step %lld  elapsed %.0f s%s  %s\n", s.phase.c_str(), 100.0 * s.fraction,
                 static_cast<long long>(s.step), clk->elapsed(), eta, s.detail.c_str());
    std::fflush(stderr);
  };
}

Reply json(ordered_json j, int code = 0) {
  Reply r;
  r.json = std::move(j);
  r.code = code;
  return r;
}

Reply cmd_keys(const Args&) {
  Reply r;
  char line[1024];
  for (const auto& k : pcc::config_keys()) {
    std::snprintf(line, sizeof line, "%-42s %-8s %-14s %s\n", k.key.c_str(), k.unit.c_str(), k.default_value.c_str(), k.doc.c_str());
    r.text += line;
  }
  return r;
}

Reply cmd_check(const Args& a) {  // the biaxial job's input checks, nothing run
  const pcc::Config c = load_config(a);
  ordered_json j;
  j["ok"] = true;
  j["solution"] = c.corrosion.solution;
  j["days"] = c.corrosion.days;
  if (!a.flaws.empty()) {
    pcc::parse_flaw_layout(a.flaws);
    j["flaws"] = a.flaws;
  }
  j["estimated_particles"] = pcc::estimated_particles(c);
  return json(j);
}

Reply cmd_config(const Args& a) {
  Reply r;
  r.text = load_config(a).to_commented_yaml();
  return r;
}

Reply cmd_bench(const Args& a) {
  if (a.case_dir.empty()) throw pcc::InputError("bench needs --case DIR");
  if (a.steps < 2) throw pcc::InputError("--steps must be >= 2");
  const auto r = pcc::run_peer_bench(a.case_dir, a.threads < 0 ? 1 : a.threads, a.steps, a.tile,
                                     a.backend.empty() ? "auto" : a.backend, a.order);
  return json(pcc::bench_json(r, a.order));
}

Reply cmd_genesis(const Args& a) {
  if (a.out.empty()) throw pcc::InputError("genesis needs --out SAMPLE.h5");
  const pcc::Config c = load_config(a);
  return json(pcc::run_genesis_job(c, a.out, make_progress(c)));
}

Reply cmd_corrode(const Args& a) {
  if (a.out.empty()) throw pcc::InputError("corrode needs --out SAMPLE.h5");
  const pcc::Config c = load_config(a);
  if (c.corrosion.solution == "air")  // issue 30: corrode without a solution wrote an untreated copy
    throw pcc::InputError("corrode needs --solution NAME (pH3, pH5, pH7, distilled_water, custom) and --days D");
  return json(pcc::run_corrode_job(c, a.sample, a.out, make_progress(c)));
}

Reply cmd_creep(const Args& a) {  // stress-corrosion creep: a held fraction of the peak in simulated time
  pcc::CreepJob job;
  job.config = load_config(a);
  job.sample_file = a.sample;
  job.result_file = a.out;
  job.peak_deviatoric_stress = a.peak_mpa * 1e6;
  return json(pcc::run_creep_job(job, make_progress(job.config)));
}

Reply cmd_front_fit(const Args& a) {  // the corrosion front's constants per solution (pcc/front.hpp)
  const pcc::Config c = load_config(a);
  pcc::FrontGeometry ref;
  ref.width = c.corrosion.front_reference_width;
  ref.height = c.corrosion.front_reference_height;
  ref.cell = c.corrosion.front_cell_size;
  nlohmann::ordered_json j;
  j["reference_width"] = ref.width;
  j["reference_height"] = ref.height;
  j["cell_size"] = ref.cell;
  j["exposed_faces"] = "all";
  j["consumption_rule"] = "k = b2 / (1 d)";
  for (const std::string s : {"pH3", "pH5", "pH7", "distilled_water"}) {
    if (!a.solution.empty() && a.solution != s) continue;
    const auto kin = pcc::kinetics_for(s);
    const pcc::FrontFit f = pcc::fit_front(kin, ref, true, pcc::front_preset_diffusivity(s));
    const pcc::FrontFit p = pcc::fit_front(kin, ref, false, pcc::front_preset_diffusivity(s));
    auto& o = j["solutions"][s];
    o["diffusivity"] = f.diffusivity;
    o["consumption"] = f.consumption;
    o["rate_factor"] = f.rate_factor;
    o["days"] = f.days;
    o["eq9_damage"] = f.target;
    o["model_mean_damage"] = f.fitted;
    o["max_error"] = f.max_error;
    o["iterations"] = f.iterations;
    o["penetration_depth"] = f.penetration_depth();
    o["diffusion_length_60d"] = f.diffusion_length(60);
    o["preset_diffusivity"] = p.diffusivity;
    o["preset_rate_factor"] = p.rate_factor;
    o["preset_max_error"] = p.max_error;
  }
  return json(j);
}

Reply cmd_nmr(const Args& a) { return json(pcc::run_nmr_job(a.targets.empty() ? pcc::table2_default_path() : a.targets)); }

Reply cmd_cracks(const Args& a) {
  if (a.result.empty()) throw pcc::InputError("cracks needs --result RESULT.h5 (a pcc_lab biaxial --out file)");
  return json(pcc::run_cracks_job(a.result, a.crack));
}

Reply cmd_probe(const Args& a) {  // the virtual NMR probe on a saved sample (optionally against a reference)
  if (a.sample.empty()) throw pcc::InputError("probe needs --sample SAMPLE.h5 [--targets REFERENCE.h5]");
  return json(pcc::run_probe_job(load_config(a), a.sample, a.targets, a.out));
}

Reply cmd_damage(const Args& a) { return json(pcc::run_damage_job(load_config(a))); }

Reply cmd_campaign(const Args& a) {
  pcc::Config c = load_config(a);
  if (a.threads < 0) c.simulation.threads = 1;  // one thread per run unless --threads (0: cores / workers)
  if (a.out.empty()) throw pcc::InputError("campaign needs --out DIR");
  if (!a.runs.empty() && !a.summary_only) throw pcc::InputError("--runs goes with --summary-only");
  if (a.summary_only && !a.runs.empty()) {  // any folder of run JSONs (the ROS campaign's): every flawed run in it
    const int n = pcc::write_table8_from_folder(a.runs, a.out);
    return json({{"runs_dir", a.runs}, {"runs", n}, {"table8_csv", a.out + "/table8.csv"}, {"table8_md", a.out + "/table8.md"}});
  }
  if (a.summary_only) {  // a partial or running campaign: its tables from the JSONs present, nothing run
    if (!std::filesystem::is_directory(a.out + "/runs")) throw pcc::InputError("campaign --summary-only: no " + a.out + "/runs");
    auto cases = pcc::campaign_matrix(a.matrix, a.has_seeds ? a.seeds : 5, c.seed);
    if (a.matrix == "characterisation") {
      if (!a.solution.empty()) {  // one condition (the ROS pipeline, launch/characterisation.launch)
        const double days = c.corrosion.solution == "air" ? 0.0 : c.corrosion.days;
        std::vector<pcc::CampaignCase> one;
        for (const auto& k : cases)
          if (k.solution == c.corrosion.solution && k.days == days) one.push_back(k);
        if (one.empty()) {  // a condition outside the matrix: its cases by the same rule
          for (auto k : cases)
            if (k.solution == cases.front().solution && k.days == cases.front().days) {
              k.solution = c.corrosion.solution;
              k.days = days;
              one.push_back(k);
            }
        }
        cases = one;
      }
      pcc::write_characterisation(a.out, cases);
      return json({{"matrix", a.matrix}, {"characterisation_csv", a.out + "/characterisation.csv"},
                   {"characterisation_md", a.out + "/characterisation.md"}});
    }
    pcc::write_table8(a.out, cases);
    return json({{"matrix", a.matrix}, {"table8_csv", a.out + "/table8.csv"}, {"table8_md", a.out + "/table8.md"}});
  }
  if (a.has_confinement && !(a.confinement >= 0 && a.confinement <= 1e9))
    throw pcc::InputError("--confining-stress must be a confining stress in Pa in [0, 1e9], got " + std::to_string(a.confinement));
  c.test.confining_stress = a.has_confinement ? a.confinement : pcc::campaign_default_confinement(a.matrix);
  const bool quiet = !c.output.progress;
  auto log = [&](const std::string& m) {
    if (!quiet) std::fprintf(stderr, "[pcc_lab] campaign %s\n", m.c_str());
  };
  if ((a.submit || !a.sbatch_options.empty()) && !a.slurm) throw pcc::InputError("--submit and --sbatch-option go with --slurm");
  if (a.slurm && a.task >= 0) throw pcc::InputError("--slurm writes the array; --task runs one of its tasks: not both");
  if (a.slurm) {  // a Slurm job array of the matrix (jobs/slurm.hpp)
    pcc::SlurmRequest rq;
    rq.matrix = a.matrix;
    rq.out_dir = a.out;
    rq.seeds = a.has_seeds ? a.seeds : 5;
    rq.sbatch_options = a.sbatch_options;
    rq.cli = std::filesystem::read_symlink("/proc/self/exe").string();
    rq.submit = a.submit;
    if (a.has_workers) throw pcc::InputError("--workers does not go with --slurm: Slurm runs the tasks side by side (--threads T: each task's threads and CPUs)");
    rq.threads = c.simulation.threads;  // --threads T: each task's threads and --cpus-per-task (1 unless given)
    pcc::campaign_matrix(a.matrix, rq.seeds, c.seed);  // a bad matrix name fails before any file
    return json(pcc::slurm_json(pcc::write_slurm_campaign(c, rq)));
  }
  if (a.task >= 0) {  // one Slurm array task: the case's run JSON, as the local campaign writes it
    const auto r = pcc::run_campaign_task(c, a.matrix, a.out, a.has_seeds ? a.seeds : 5, static_cast<int>(a.task), log);
    auto j = pcc::campaign_json(r, a.matrix, c.test.confining_stress);
    j["task"] = a.task;
    return json(j, r.failed ? 1 : 0);
  }
  const auto r = pcc::run_campaign(c, a.matrix, a.out, a.has_seeds ? a.seeds : 5, a.workers, log);
  return json(pcc::campaign_json(r, a.matrix, c.test.confining_stress), r.failed ? 1 : 0);
}

Reply cmd_envelope(const Args& a) {
  pcc::Config c = load_config(a);
  if (a.threads < 0) c.simulation.threads = 1;  // one thread per run unless --threads (0: cores / workers)
  if (a.out.empty()) throw pcc::InputError("envelope needs --out DIR (its runs, envelope.json and envelope_points.csv)");
  const std::vector<double> conf = a.confinements.empty() ? std::vector<double>{0, 5e6, 10e6, 20e6, 30e6} : a.confinements;
  const bool quiet = !c.output.progress;
  auto j = pcc::run_envelope(c, conf, a.has_seeds ? a.seeds : 3, a.out, a.workers, [&](const std::string& m) {
    if (!quiet) std::fprintf(stderr, "[pcc_lab] envelope %s\n", m.c_str());
  });
  const int code = j["failed"].get<int>() || j.contains("error") ? 1 : 0;
  return json(std::move(j), code);
}

/// --base-measured PEAK_MPA,E_GPA,NU
pcc::MacroProps base_measured(const Args& a) {
  std::vector<double> v;
  std::stringstream ss(a.base_measured);
  for (std::string item; std::getline(ss, item, ',');) v.push_back(to_double("--base-measured", item));
  if (v.size() != 3 || !(v[0] > 0) || !(v[1] > 0) || !(v[2] > 0 && v[2] < 0.5))
    throw pcc::InputError("--base-measured expects PEAK_MPA,E_GPA,NU (three positive numbers, nu < 0.5), got '" +
                          a.base_measured + "'");
  pcc::MacroProps m;
  m.peak = v[0] * 1e6;
  m.E = v[1] * 1e9;
  m.nu = v[2];
  m.runs = a.seeds;
  return m;
}

Reply cmd_calibrate(const Args& a) {
  const pcc::Config c = load_config(a);
  pcc::CalibrationTargets tg;
  tg.tol_peak = tg.tol_E = tg.tol_nu = a.tolerance;
  const int workers = a.has_workers ? a.workers : 1;
  const pcc::MacroProps measured = a.base_measured.empty() ? pcc::MacroProps{} : base_measured(a);
  // --out is rewritten after every iteration (marked "in progress"), so an interrupted calibration
  // restarts from its last parameters: pcc_lab calibrate --config CALIBRATED.yaml ...
  const auto r = pcc::calibrate(c, tg, a.seeds, a.max_iter, [&](const pcc::CalibrationIteration& it) {
    std::fprintf(stderr,
                 "[pcc_lab] calibrate iteration %d: E*=%.17g Pa Ebar=%.17g Pa kn/ks=%.17g strength=%.17g+-%.17g Pa -> "
                 "peak %.2f+-%.2f MPa E %.2f+-%.2f GPa nu %.3f+-%.3f\n",
                 it.iteration, it.contact_modulus, it.bond_modulus, it.stiffness_ratio, it.strength_mean,
                 it.strength_std, it.result.peak / 1e6, it.result.peak_std / 1e6, it.result.E / 1e9,
                 it.result.E_std / 1e9, it.result.nu, it.result.nu_std);
    if (!a.out.empty())
      pcc::write_calibrated_config(a.out, it.config, a.seeds, it.iteration, "in progress: this iteration's parameters, measured as logged");
  }, workers, a.base_measured.empty() ? nullptr : &measured);
  ordered_json j = pcc::calibration_json(r, tg, a.seeds, workers);
  if (!a.out.empty()) {
    pcc::write_calibrated_config(a.out, r.calibrated, a.seeds, static_cast<int>(r.iterations.size()),
                                 r.converged ? "converged: yes" : "converged: no");
    j["config_file"] = a.out;
  }
  return json(j, r.converged ? 0 : 4);
}

Reply cmd_inverse(const Args& a) {
  const pcc::Config c = load_config(a);
  std::vector<pcc::InverseTarget> targets;
  if (a.forward_check && !a.targets.empty())
    throw pcc::InputError("inverse: --targets and --forward-check exclude each other (the forward check makes its own targets)");
  if (a.forward_check) targets = pcc::forward_targets(c, {"pH3", "pH5", "pH7", "distilled_water"}, {20, 40, 60}, a.seeds);
  else if (!a.targets.empty()) targets = pcc::load_inverse_targets(a.targets);
  else throw pcc::InputError("inverse needs --targets FILE.csv (solution,days,peak_mpa) or --forward-check");
  const auto r = pcc::inverse_analysis(c, targets, a.seeds, 0.005, [&](const std::string& m) {
    if (c.output.progress) std::fprintf(stderr, "[pcc_lab] inverse %s\n", m.c_str());
  });
  for (std::size_t k = 0; k < r.targets.size(); ++k)
    if (!r.converged[k])
      std::fprintf(stderr, "pcc_lab: inverse: %s %g d not converged: %s\n", r.targets[k].solution.c_str(),
                   r.targets[k].days, r.reasons[k].c_str());
  // not converged: the numbers are there, marked, and the exit says so
  return json(pcc::inverse_json(r, a.seeds), r.all_converged() ? 0 : 4);
}

Reply cmd_biaxial(const Args& a) {
  if (a.checkpoint_every < 0) throw pcc::InputError("--checkpoint-every must be >= 0, got " + std::to_string(a.checkpoint_every));
  if (a.checkpoint_every > 0 && a.checkpoint.empty()) throw pcc::InputError("--checkpoint-every needs --checkpoint FILE.h5");
  if (!a.checkpoint.empty() && a.checkpoint_every == 0) throw pcc::InputError("--checkpoint needs --checkpoint-every N (cycles)");
  // a resumed run may go on writing the checkpoint it resumed (each write replaces it atomically)
  if (!a.resume.empty() && (!a.config.empty() || !a.sets.empty() || a.has_seed || !a.sample.empty() || !a.flaws.empty() ||
                            !a.solution.empty() || !a.days.empty()))
    throw pcc::InputError("--resume continues the checkpoint's own run: --config, --set, --seed, --sample, --flaws, "
                          "--solution and --days do not apply (only --out, --threads, --quiet, --checkpoint*)");
  const pcc::Config c = load_config(a);
  pcc::BiaxialJob job;
  job.config = c;
  job.sample_file = a.sample;
  job.flaw_layout = a.flaws;
  job.result_file = a.out;
  job.checkpoint_file = a.checkpoint;
  job.checkpoint_every = a.checkpoint_every;
  job.resume_file = a.resume;
  return json(pcc::run_biaxial_job(job, make_progress(c)));
}

// ucs, brazilian, tension: the loading test of one type (test.type) on its specimen (sample.shape), unconfined
Reply run_test_type(const Args& a, const char* type) {
  if (!a.resume.empty() || !a.checkpoint.empty()) throw pcc::InputError("--checkpoint and --resume: use pcc_lab biaxial --set test.type=" + std::string(type));
  pcc::Config c = load_config(a);
  for (const auto& set : a.sets) {  // what the command fixes is not silently replaced (issue 30)
    const std::string key = set.substr(0, set.find('='));
    if (key == "test.type" && c.test.type != type)
      throw pcc::InputError("--set " + set + ": pcc_lab " + a.cmd + " runs test.type " + type + " (use the command of that test)");
    if (key == "test.confining_stress" && c.test.confining_stress != 0)
      throw pcc::InputError("--set " + set + ": pcc_lab " + a.cmd + " is unconfined (pcc_lab biaxial --set test.type=" + type +
                            " takes a confining stress)");
  }
  c.test.type = type;
  c.test.confining_stress = 0;
  if (a.sample.empty()) c.sample.shape = pcc::specimen_shape(pcc::test_type(type));
  if (!a.flaws.empty() && c.test.type == "brazilian") throw pcc::InputError("--flaws: the Brazilian disc takes no flaw layout");
  c.validate();
  pcc::BiaxialJob job;
  job.config = c;
  job.sample_file = a.sample;
  job.flaw_layout = a.flaws;
  job.result_file = a.out;
  return json(pcc::run_biaxial_job(job, make_progress(c)));
}
Reply cmd_ucs(const Args& a) { return run_test_type(a, "ucs"); }
Reply cmd_brazilian(const Args& a) { return run_test_type(a, "brazilian"); }
Reply cmd_tension(const Args& a) { return run_test_type(a, "direct_tension"); }

const std::vector<std::string> kRun = {"--config", "--set", "--seed", "--threads", "--quiet", "--force"};
std::vector<std::string> with_run(std::vector<std::string> extra) {
  extra.insert(extra.begin(), kRun.begin(), kRun.end());
  return extra;
}

const std::vector<Command>& commands() {
  static const std::vector<Command> t = {
      {"biaxial", with_run({"--sample", "--out", "--solution", "--days", "--flaws", "--checkpoint", "--checkpoint-every", "--resume"}), cmd_biaxial},
      {"ucs", with_run({"--sample", "--out", "--solution", "--days", "--flaws"}), cmd_ucs},
      {"brazilian", with_run({"--sample", "--out", "--solution", "--days"}), cmd_brazilian},
      {"tension", with_run({"--sample", "--out", "--solution", "--days", "--flaws"}), cmd_tension},
      {"genesis", with_run({"--out"}), cmd_genesis},
      {"creep", with_run({"--sample", "--out", "--solution", "--stress-ratio", "--peak-mpa", "--max-days"}), cmd_creep},
      {"front-fit", {"--config", "--set", "--solution"}, cmd_front_fit},
      {"corrode", with_run({"--sample", "--solution", "--days", "--out"}), cmd_corrode},
      {"calibrate", with_run({"--seeds", "--max-iter", "--tolerance", "--workers", "--out", "--base-measured"}), cmd_calibrate},
      {"inverse", with_run({"--targets", "--forward-check", "--seeds"}), cmd_inverse},
      {"campaign", with_run({"--matrix", "--out", "--seeds", "--workers", "--confining-stress", "--confinement", "--summary-only", "--runs", "--solution", "--days", "--slurm", "--submit", "--sbatch-option", "--task"}), cmd_campaign},
      {"envelope", with_run({"--confinements", "--seeds", "--solution", "--days", "--out", "--workers"}), cmd_envelope},
      {"cracks", {"--result", "--tip-distance", "--link-distance", "--bridge-halfwidth", "--touch-distance", "--early-cracks"}, cmd_cracks},
      {"nmr", {"--targets"}, cmd_nmr},
      {"probe", {"--config", "--set", "--sample", "--targets", "--out"}, cmd_probe},
      {"damage", {"--config", "--set", "--solution", "--days"}, cmd_damage},
      {"bench", {"--case", "--threads", "--steps", "--tile", "--backend", "--order"}, cmd_bench},
      {"config", {"--config", "--set", "--seed", "--threads", "--solution", "--days"}, cmd_config},
      {"keys", {}, cmd_keys},
      {"check", {"--config", "--set", "--seed", "--solution", "--days", "--flaws"}, cmd_check},
  };
  return t;
}

int dispatch(int argc, char** argv) {
  const std::string first = argc >= 2 ? argv[1] : "";
  if (first == "--help" || first == "-h" || first == "help") {
    std::printf(kUsage, pcc::version());
    return 0;
  }
  if (first == "--version") {
    std::printf("pcc_lab %s (git %s)\n", pcc::version(), pcc::git_commit());
    return 0;
  }
  Args a;
  try {
    a = parse(argc, argv);
  } catch (const CLI::Success&) {
    return 0;  // a command's --help
  }
  for (const auto& c : commands())
    if (a.cmd == c.name) {
      const Reply r = c.run(a);
      if (r.json.is_null()) std::cout << r.text;
      else std::cout << r.json.dump() << std::endl;
      return r.code;
    }
  throw pcc::InputError("unknown command '" + a.cmd + "'");
}

}  // namespace

int main(int argc, char** argv) {
  pcc::set_command_line(argc, argv);  // provenance of the files this run writes
  try {
    return dispatch(argc, argv);
  } catch (const pcc::InputError& e) {
    std::fprintf(stderr, "pcc_lab: error: %s\n", e.what());
    return 2;
  } catch (const pcc::NumericalError& e) {
    std::fprintf(stderr, "pcc_lab: error: %s\n", e.what());
    return 3;
  } catch (const pcc::IoError& e) {  // the result did not reach the disk: no JSON was printed
    std::fprintf(stderr, "pcc_lab: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcc_lab: internal error: %s\n", e.what());
    return 1;
  }
}
