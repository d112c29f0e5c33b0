// pcc_lab core: HDF5 results and sample state (ROS-free). Every dataset carries `units` and
// `description` attributes; the root carries program, version, seed and the full config (YAML).
#pragma once
#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pcc_lab/lab/biaxial.hpp"
#include "pcc_lab/lab/flaws.hpp"
#include "pcc_lab/engine/simulation.hpp"
#include "pcc_lab/lab/creep.hpp"

namespace pcc {

/// Thin RAII handle over an HDF5 file, with typed writers used by the result and sample files.
/// Writes an HDF5 file safely: the data go to `<path>.part`, and close() flushes, checks every error
/// (a full disk, an I/O error) and only then renames it to `path`. A writer destroyed without close()
/// (an exception on the way) removes its `.part` file: an existing file at `path` is never replaced by a
/// broken one. Errors throw IoError naming the file and the cause.
class H5Writer {
 public:
  explicit H5Writer(const std::string& path);
  ~H5Writer();
  /// Flush, close and move into place; throws IoError if anything did not reach the disk.
  void close();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;
  void group(const std::string& path);
  void dataset(const std::string& path, const std::vector<double>& v, const std::string& units, const std::string& doc);
  void dataset(const std::string& path, const std::vector<std::int64_t>& v, const std::string& units, const std::string& doc);
  void dataset(const std::string& path, const std::vector<std::int32_t>& v, const std::string& units, const std::string& doc);
  void attr(const std::string& obj, const std::string& name, const std::string& value);
  void attr(const std::string& obj, const std::string& name, double value);
  void attr(const std::string& obj, const std::string& name, std::int64_t value);
  void flush();
  long long id() const { return file_; }

 private:
  long long file_ = -1;
  std::string path_, part_;
};

/// A deadline on reading one file (issue 30): libhdf5 1.10 can loop for ever on some damaged files (a zeroed
/// global heap under a string attribute spins in H5HG_read). Every reader holds one while it reads; if the
/// outermost has not ended after PCC_LAB_READ_TIMEOUT_S seconds (default 60) plus 1 s per MB of the file,
/// the process prints "error: '<file>' ... a corrupt HDF5 file" and exits with status 2: refused, never
/// a hang. A fault (SIGSEGV, SIGBUS) inside the read is the file's too: the same message and exit 2. Nested
/// watches (a reader calling a reader) keep the outer deadline.
struct ReadWatch {
  explicit ReadWatch(const std::string& path);
  ~ReadWatch();
  ReadWatch(const ReadWatch&) = delete;
  ReadWatch& operator=(const ReadWatch&) = delete;
  static void begin(const std::string& path);
  static void end();
};

/// Refuse to replace `path` when it exists and is not a pcc_lab HDF5 file of `kind` (a file of another kind,
/// a non-HDF5 file, a link or special file): InputError naming both kinds.
void refuse_replacing_other_kind(const std::string& path, const std::string& kind);

/// A write that did not reach the disk (full file system, I/O error): CLI exit 1 with the message, no result.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Write the sample state (particles, bonds with their forces and damage, walls, contact history).
void write_state(H5Writer& w, const Simulation& sim);
/// Stress-strain table and crack events.
void write_record(H5Writer& w, const std::vector<StressStrainSample>& rec);
void write_cracks(H5Writer& w, const std::vector<CrackEvent>& cracks);
/// The strain-time table of a held load (creep.hpp; config/schema.yaml's `creep`).
void write_creep(H5Writer& w, const std::vector<CreepSample>& rec);
std::vector<CreepSample> read_creep(const std::string& path);
/// A creep (held-load) result: header (kind creep_result), state, cracks, /creep and the summary JSON.
void write_creep_result(const std::string& path, const Simulation& sim, const Config& cfg, const std::vector<CreepSample>& rec,
                        const std::string& summary_json);
/// Root attributes: program, version, seed, config YAML, plus extra string attributes.
void write_header(H5Writer& w, const Config& cfg, const std::map<std::string, std::string>& extra = {});

/// A complete sample file (for `pcc_lab genesis --out` and later reuse).
/// `held` (optional): the strain-time record of a corrosion under load, written as /creep.
void save_sample(const std::string& path, const Simulation& sim, const Config& cfg,
                 const std::map<std::string, std::string>& extra = {}, const std::vector<CreepSample>* held = nullptr);
/// Load a sample file into sim (particles, bonds, walls, contact history, cracks). The config stored
/// in the file is returned (its sample/material sections describe the sample).
Config load_sample(const std::string& path, Simulation& sim);
/// The same for a file of the given kind ("sample", "checkpoint"): refuses another kind (a biaxial result
/// is not a sample) and checks every field (finite, positive where it must be, bonds between two existing
/// particles, particles inside the walls), naming the dataset and row of the first bad value.
Config load_state_file(const std::string& path, Simulation& sim, const std::string& want_kind);

/// The treatment a saved sample has had (root attributes written by `pcc_lab corrode`): solution "air"
/// and days 0 for an untreated one.
struct SampleTreatment {
  std::string solution = "air";
  double days = 0, bond_damage = 0;
  std::int64_t corrosion_cracks = 0;
  bool treated() const { return solution != "air" && days > 0; }
};
SampleTreatment read_sample_treatment(const std::string& path);
/// The config a sample, result or checkpoint file was made with (root attribute `config`).
Config read_stored_config(const std::string& path);
/// The HDF5 library of Debian is not thread-safe: every access from threads that may run side by side (a
/// campaign's workers) holds this lock.
std::mutex& hdf5_mutex();
/// What a biaxial result file holds for the crack analysis.
struct StoredTest {
  std::vector<StressStrainSample> record;
  std::vector<CrackEvent> cracks;
  std::size_t first_loading_crack = 0;  ///< index of the first crack of the axial stage
  std::vector<Flaw> flaws;
  std::vector<double> radii;            ///< particle radii at the end of the test [m]
  std::string summary_json;             ///< the run's summary (attribute /summary/summary_json), if any
};
/// Read a biaxial result file (`pcc_lab biaxial --out`). Throws InputError naming what is missing.
StoredTest read_stored_test(const std::string& path);
/// Checkpoint of a biaxial test in progress (`pcc_lab biaxial --checkpoint FILE --checkpoint-every N`):
/// a sample file (particles, bonds with their history, walls, contacts, cracks, genesis record) plus
/// /stress_strain (the rows so far) and /checkpoint: the contact stiffnesses, the wall candidates with
/// their shear history, the engine's Verlet reference state (EngineState), the contact parameters, the
/// cycle context, the test's state (BiaxialTestState) and the job's pre-test results (`job_json`).
/// Written to PATH.tmp, then renamed: a kill never leaves a half-written checkpoint.
void write_checkpoint(const std::string& path, const Simulation& sim, const Config& cfg, const BiaxialTest& test,
                      const std::string& job_json);
struct Checkpoint {
  Config config;            ///< the run's full config
  BiaxialTestState test;
  std::string job_json;
};
/// Restore a checkpoint into sim (constructed from any config: its state is replaced; the engine is
/// ready for the next cycle). Throws InputError naming the file and what is missing.
Checkpoint load_checkpoint(const std::string& path, Simulation& sim);
/// Read the YAML config stored in a file's root attribute `config`.
std::string read_config_text(const std::string& path);

/// Write a complete biaxial result file (kind biaxial_result): header with `cfg`, the stress-strain record,
/// cracks, the final state, the summary as attributes and the flaws.
void write_result(const std::string& path, const Simulation& sim, const Config& cfg, const BiaxialTest& test,
                  const nlohmann::ordered_json& summary, const std::vector<Flaw>& flaws = {});

}  // namespace pcc
