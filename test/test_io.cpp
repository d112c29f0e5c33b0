// HDF5: a saved sample reloads bit for bit and continues identically; results carry units and config.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "pcc_lab/jobs/app.hpp"
#include "pcc_lab/lab/genesis.hpp"
#include "pcc_lab/io/hdf5_io.hpp"
#include "pcc_lab/base/schema.hpp"
#include "small_sample.hpp"

using namespace pcc;

TEST(Hdf5, SampleRoundTripAndRestart) {
  Config c = pcc_test::small_config(2);
  Simulation a(engine_params(c));
  run_genesis(a, c);
  const std::string path = testing::TempDir() + "/pcc_sample_rt.h5";
  save_sample(path, a, c);
  Simulation b(engine_params(c));
  Config stored = load_sample(path, b);
  EXPECT_EQ(stored.to_yaml(), c.to_yaml());
  EXPECT_EQ(a.particles.x, b.particles.x);
  EXPECT_EQ(a.particles.vx, b.particles.vx);
  EXPECT_EQ(a.bonds.fn, b.bonds.fn);
  EXPECT_EQ(a.bonds.sigma_c, b.bonds.sigma_c);
  EXPECT_EQ(a.walls[kTop].pos, b.walls[kTop].pos);
  // restart: both continue the same way (a reload forces a list rebuild: same physics, bit for bit
  // once both have rebuilt at the same step)
  a.invalidate();
  b.dt = a.dt;
  run_cycles(a, 300);
  run_cycles(b, 300);
  EXPECT_EQ(a.particles.x, b.particles.x);
  std::remove(path.c_str());
}

TEST(Hdf5, ResultFileHasUnitsConfigAndTables) {
  BiaxialJob job;
  job.config = pcc_test::small_config(1);
  job.result_file = testing::TempDir() + "/pcc_result.h5";
  auto j = run_biaxial_job(job);
  hid_t f = H5Fopen(job.result_file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* ds : {"/stress_strain/axial_strain", "/stress_strain/axial_stress", "/cracks/x", "/cracks/mode",
                         "/particles/x", "/bonds/sigma_c", "/bonds/intact"}) {
    EXPECT_GT(H5Lexists(f, ds, H5P_DEFAULT), 0) << ds;
    hid_t d = H5Dopen2(f, ds, H5P_DEFAULT);
    EXPECT_GT(H5Aexists(d, "units"), 0) << ds;
    H5Dclose(d);
  }
  for (const char* at : {"config", "seed", "version", "program"}) EXPECT_GT(H5Aexists(f, at), 0) << at;
  H5Fclose(f);
  EXPECT_FALSE(read_config_text(job.result_file).empty());
  std::remove(job.result_file.c_str());
}

TEST(Schema, ResultTablesAreTheSchemasColumnsWithItsUnits) {
  // every /stress_strain and /cracks column of the schema that the CLI writes is in the result file, with
  // the schema's units; the logger-only columns (seq_no, stamp) are not
  BiaxialJob job;
  job.config = pcc_test::small_config(1);
  job.config.test.stop_at_fraction_of_peak = 0.95;
  job.result_file = testing::TempDir() + "/pcc_schema.h5";
  run_biaxial_job(job);
  hid_t f = H5Fopen(job.result_file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  int checked = 0;
  for (const char* table : {"stress_strain", "cracks"})
    for (const auto& c : data_schema().table(table)) {
      const std::string ds = std::string("/") + table + "/" + c.name;
      if (c.source == "logger") {
        EXPECT_EQ(H5Lexists(f, ds.c_str(), H5P_DEFAULT), 0) << ds;
        continue;
      }
      ASSERT_GT(H5Lexists(f, ds.c_str(), H5P_DEFAULT), 0) << ds;
      hid_t d = H5Dopen2(f, ds.c_str(), H5P_DEFAULT);
      hid_t a = H5Aopen(d, "units", H5P_DEFAULT);
      hid_t t = H5Aget_type(a);
      std::string units;
      if (H5Tis_variable_str(t) > 0) {
        char* v = nullptr;
        H5Aread(a, t, &v);
        units = v ? v : "";
        H5free_memory(v);
      } else {
        units.assign(H5Tget_size(t), '\0');
        H5Aread(a, t, &units[0]);
        units = units.c_str();
      }
      EXPECT_EQ(units, c.units) << ds;
      H5Tclose(t);
      H5Aclose(a);
      H5Dclose(d);
      ++checked;
    }
  EXPECT_EQ(checked, 21);
  H5Fclose(f);
  std::remove(job.result_file.c_str());
  // the campaign matrix comes from the schema too
  EXPECT_EQ(data_schema().matrix("table7").betas_deg, (std::vector<double>{45, 75, 105}));
  EXPECT_EQ(data_schema().matrix("table7").default_confinement, 0.0);
  EXPECT_THROW(data_schema().matrix("table99"), InputError);
}

namespace {
/// The field names of a record's descriptor (record.hpp), in order.
template <class R>
std::vector<std::string> descriptor_names() {
  std::vector<std::string> n;
  for_each_field<R>([&](const auto& fd) { n.push_back(fd.name); });
  return n;
}
std::vector<std::string> schema_names(const char* table) {
  std::vector<std::string> n;
  for (const auto& c : data_schema().table(table))
    if (c.source != "logger") n.push_back(c.name);
  return n;
}
}  // namespace

TEST(Schema, EachRecordIsDescribedOnceAndTheSchemaAgrees) {
  // the record descriptors (CrackEvent::fields, StressStrainSample::fields) are the schema's columns, in order:
  // the HDF5 writer and reader, the checkpoint and the Python side (schema.yaml) read the same description
  EXPECT_EQ(descriptor_names<CrackEvent>(), schema_names("cracks"));
  EXPECT_EQ(descriptor_names<StressStrainSample>(), schema_names("stress_strain"));
  // and a result written and read back holds every field of every record, bit for bit
  Config c = pcc_test::small_config(2);
  c.test.stop_at_fraction_of_peak = 0.95;
  BiaxialJob job;
  job.config = c;
  job.result_file = testing::TempDir() + "/pcc_records.h5";
  const auto j = run_biaxial_job(job);
  const StoredTest t = read_stored_test(job.result_file);
  ASSERT_FALSE(t.cracks.empty());
  ASSERT_FALSE(t.record.empty());
  std::int64_t tensile = 0, shear = 0;
  for (std::size_t k = t.first_loading_crack; k < t.cracks.size(); ++k) {
    if (t.cracks[k].cause != CrackCause::load) continue;
    tensile += t.cracks[k].mode == CrackMode::tensile;
    shear += t.cracks[k].mode == CrackMode::shear;
  }
  EXPECT_EQ(tensile, j["tensile_cracks"].get<std::int64_t>());
  EXPECT_EQ(shear, j["shear_cracks"].get<std::int64_t>());
  EXPECT_EQ(t.record.back().tensile_cracks, tensile);
  double peak = 0;
  for (const auto& r : t.record) peak = std::max(peak, r.axial_stress);
  EXPECT_DOUBLE_EQ(peak / 1e6, j["peak_axial_stress_mpa"].get<double>());
  std::remove(job.result_file.c_str());
}

TEST(Schema, ABrokenSchemaFileIsAClearError) {
  const std::string p = testing::TempDir() + "/bad_schema.yaml";
  FILE* fp = std::fopen(p.c_str(), "w");
  std::fputs("tables: {stress_strain: [{name: step}]}\nmatrices: {}\n", fp);
  std::fclose(fp);
  try {
    load_schema(p);
    FAIL() << "accepted a schema without dtype/units";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_schema.yaml"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_schema(testing::TempDir() + "/no_such_schema.yaml"), InputError);
  std::remove(p.c_str());
}

TEST(Hdf5, ABiaxialResultOrACorruptSampleIsRefusedNamingTheField) {
  // a result file records a test (its bonds broken by it): not a sample
  BiaxialJob job;
  job.config = pcc_test::small_config(1);
  job.config.test.stop_at_fraction_of_peak = 0.95;
  job.result_file = testing::TempDir() + "/pcc_not_a_sample.h5";
  run_biaxial_job(job);
  Simulation s(engine_params(job.config));
  try {
    load_sample(job.result_file, s);
    FAIL() << "a biaxial result loaded as a sample";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("biaxial_result"), std::string::npos) << e.what();
  }
  std::remove(job.result_file.c_str());
  // a sample with one bad value: the error names the dataset and the row
  Simulation g(engine_params(job.config));
  run_genesis(g, job.config);
  const std::string p = testing::TempDir() + "/pcc_bad_sample.h5";
  struct Case {
    const char* what;
    std::function<void(Simulation&)> spoil;
  };
  const std::vector<Case> cases = {
      {"/particles/radius", [](Simulation& t) { t.particles.r[5] = std::nan(""); }},
      {"/particles/radius", [](Simulation& t) { t.particles.r[5] = -1e-4; }},
      {"outside the walls", [](Simulation& t) { t.particles.x[7] = 10.0; }},
      {"joins a particle to itself", [](Simulation& t) { t.bonds.j[2] = t.bonds.i[2]; }},
      {"/bonds/damage", [](Simulation& t) { t.bonds.damage[3] = std::nan(""); }},
      {"/bonds/sigma_c", [](Simulation& t) { t.bonds.sigma_c[4] = -5.0; }},
      // issue 30: records that contradict themselves
      {"/bonds/radius disagrees", [](Simulation& t) { t.bonds.rbar[6] *= 1.01; }},
      {"/bonds/intact and mode disagree", [](Simulation& t) { t.bonds.intact[8] = 0; }},
      {"/bonds/mode must be", [](Simulation& t) { t.bonds.mode[9] = 7; }},
      {"/walls/velocity", [](Simulation& t) { t.walls[2].vel = std::nan(""); }},
  };
  for (const auto& c : cases) {
    Simulation t = g;
    c.spoil(t);
    save_sample(p, t, job.config);
    Simulation u(engine_params(job.config));
    try {
      load_sample(p, u);
      ADD_FAILURE() << "accepted a sample with a bad " << c.what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
    }
  }
  std::remove(p.c_str());
}

TEST(Hdf5, NotASampleIsAClearError) {
  bool thrown = false;
  try {
    Simulation s(engine_params(pcc_test::small_config()));
    load_sample("/nonexistent/sample.h5", s);
  } catch (const InputError& e) {
    thrown = true;
    EXPECT_NE(std::string(e.what()).find("/nonexistent/sample.h5"), std::string::npos);
  }
  EXPECT_TRUE(thrown);
}
