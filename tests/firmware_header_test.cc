// The firmware header compiled as firmware would compile it (cc -std=c99, warnings as errors)
// and run on every raw sample: ironfit_calibrate must give the library's calibrated µT to float
// precision, and the legacy firmware formula's line, compiled against the header's
// ironfit_legacy_ constants and, with IRONFIT_LEGACY_NAMES, unchanged under its own short names,
// must give ApplyFirmwareFormula's int16 exactly.
//
// The reference for ironfit_calibrate is LibraryReference below (Calibration::Apply of
// chain.ToMicrotesla(raw), in double) for the AK8963 and LIS2MDL cases with several IMUs;
// FirmwareHeaderChipTest takes every registry chip (and generic µT input) end to end through
// the binary: `ironfit synth`, `ironfit fit --header`, the header compiled and run on the
// file's rows, against `ironfit apply` on the same rows.
#include "report/firmware_header.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "io/samples_csv.h"
#include "pipeline/imu_samples.h"
#include "report/html_report.h"
#include "report/text_report.h"
#include "sensors/sensor_registry.h"
#include "solver/firmware_formula.h"
#include "solver/imu_calibration.h"
#include "solver/synthetic.h"
#include "tests/cli_run.h"
#include "tests/test_chain.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

// The warnings firmware builds commonly turn on, beyond the issue's -Wall -Wextra: implicit
// conversions and float-to-double promotion matter on single-precision FPUs.
constexpr char kCFlags[] =
    "-std=c99 -O2 -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion -Wshadow";

// The firmware side. Each input line is "k x y z sx sy sz": the raw counts as recorded (for
// ironfit_calibrate) and the counts the legacy formula sees (LIS2MDL: after the chip subtracted
// its offset registers). Prints "sample k ok cx cy cz legacy_x legacy_y legacy_z saturated" per
// line, then the constants as the compiler read them ("legacy"; "alias" for the short names).
constexpr char kDriver[] = R"(#include <stdio.h>
#include "cal.h"

typedef int16_t int16;
static struct {
  int16 magvalue[3];
} gimuNew[IRONFIT_NUM_IMUS];

int main(void) {
  int k_imu, x, y, z, sx, sy, sz;
  while (scanf("%d %d %d %d %d %d %d", &k_imu, &x, &y, &z, &sx, &sy, &sz) == 7) {
    const int16_t raw[3] = {(int16_t)x, (int16_t)y, (int16_t)z};
    float calibrated_ut[3];
    const int ok = ironfit_calibrate(k_imu, raw, calibrated_ut);
    gimuNew[k_imu].magvalue[0] = (int16)sx;
    gimuNew[k_imu].magvalue[1] = (int16)sy;
    gimuNew[k_imu].magvalue[2] = (int16)sz;
    for (int i = 0; i < 3; ++i) {
#ifdef IRONFIT_LEGACY_NAMES
      /* The legacy firmware's line, verbatim. */
      gimuNew[k_imu].magvalue[i] = (int16)((((float)gimuNew[k_imu].magvalue[i] - offset[k_imu][i]) / scale[k_imu][i]) * sensitivity * factor[k_imu][i] * avg[k_imu]);
#else
      gimuNew[k_imu].magvalue[i] = (int16)((((float)gimuNew[k_imu].magvalue[i] - ironfit_legacy_offset[k_imu][i]) / ironfit_legacy_scale[k_imu][i]) * ironfit_legacy_sensitivity * ironfit_legacy_factor[k_imu][i] * ironfit_legacy_avg[k_imu]);
#endif
    }
    printf("sample %d %d %.9g %.9g %.9g %d %d %d %d\n", k_imu, ok, (double)calibrated_ut[0],
           (double)calibrated_ut[1], (double)calibrated_ut[2], gimuNew[k_imu].magvalue[0],
           gimuNew[k_imu].magvalue[1], gimuNew[k_imu].magvalue[2], ironfit_saturated(raw));
  }
  for (int k = 0; k < IRONFIT_NUM_IMUS; ++k) {
    printf("legacy %d %d", k, ironfit_legacy_ok[k]);
    for (int i = 0; i < 3; ++i) {
      printf(" %.9g %.9g %.9g", (double)ironfit_legacy_offset[k][i],
             (double)ironfit_legacy_scale[k][i], (double)ironfit_legacy_factor[k][i]);
    }
    printf(" %.9g %.9g %.9g\n", (double)ironfit_legacy_avg[k],
           (double)ironfit_legacy_avg_adjusted[k], (double)ironfit_legacy_sensitivity);
#ifdef IRONFIT_LEGACY_NAMES
    printf("alias %d %d", k, ironfit_legacy_ok[k]);
    for (int i = 0; i < 3; ++i) {
      printf(" %.9g %.9g %.9g", (double)offset[k][i], (double)scale[k][i], (double)factor[k][i]);
    }
    printf(" %.9g %.9g %.9g\n", (double)avg[k], (double)avg_adjusted[k], (double)sensitivity);
#endif
    printf("fit %d %d %.9g", k, ironfit_fit_ok[k], (double)ironfit_radius_ut[k]);
    for (int i = 0; i < 3; ++i) {
      printf(" %.9g %.9g", (double)ironfit_offset_ut[k][i], (double)ironfit_offset_counts[k][i]);
      for (int j = 0; j < 3; ++j) printf(" %.9g", (double)ironfit_soft_iron[k][i][j]);
    }
    printf("\n");
#ifdef IRONFIT_SENSOR_LIS2MDL
    printf("registers %d", k);
    for (int i = 0; i < 3; ++i) printf(" %d", ironfit_lis2mdl_offset_register[k][i]);
    for (int b = 0; b < 6; ++b) printf(" %d", ironfit_lis2mdl_offset_register_bytes[k][b]);
    for (int i = 0; i < 3; ++i) printf(" %d", ironfit_lis2mdl_minmax_centre_counts[k][i]);
    printf("\n");
#endif
  }
#ifdef IRONFIT_SENSOR_LIS2MDL
  printf("addresses %d %d %d %d %d %d\n", IRONFIT_LIS2MDL_OFFSET_X_REG_L,
         IRONFIT_LIS2MDL_OFFSET_X_REG_H, IRONFIT_LIS2MDL_OFFSET_Y_REG_L,
         IRONFIT_LIS2MDL_OFFSET_Y_REG_H, IRONFIT_LIS2MDL_OFFSET_Z_REG_L,
         IRONFIT_LIS2MDL_OFFSET_Z_REG_H);
#endif
  return 0;
}
)";

// Firmware that has its own `offset`, `scale`, ... must compile with the header as it comes.
constexpr char kCollidingDriver[] = R"(#include "cal.h"

static const double offset = 1.0, scale = 2.0, factor = 3.0, avg = 4.0, sensitivity = 5.0,
                    avg_adjusted = 6.0;

int main(void) {
  const int16_t raw[3] = {1, 2, 3};
  float calibrated_ut[3];
  const int ok = ironfit_calibrate(0, raw, calibrated_ut);
  return ok + (int)(offset + scale + factor + avg + sensitivity + avg_adjusted) == 0;
}
)";

// The file of the issue: firmware with its own file-scope `scale` and `offset` (which the
// short legacy names of ironfit 0.3's headers broke).
constexpr char kUserNamesDriver[] = R"(#include "cal.h"
static float scale;
static float offset;

int main(void) {
  const int16_t raw[3] = {1, 2, 3};
  float calibrated_ut[3];
  scale = 2.0f;
  offset = 1.0f;
  return ironfit_calibrate(0, raw, calibrated_ut) + (int)(scale + offset) == 0;
}
)";

// A C++ firmware including the header, with the short names.
constexpr char kCxxDriver[] = R"(#define IRONFIT_LEGACY_NAMES
#include "cal.h"
int main() {
  return ironfit_legacy_ok[0] + static_cast<int>(offset[0][0] + sensitivity + avg[0]) == -1;
}
)";

// No user-facing text of the header says "seed" or "ESEMPIO" (the words of the notes the
// legacy formula came from).
void ExpectLegacyWording(const std::string& header) {
  std::string lower = header;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  EXPECT_EQ(lower.find("seed"), std::string::npos);
  EXPECT_EQ(lower.find("esempio"), std::string::npos);
  EXPECT_NE(header.find("legacy firmware formula"), std::string::npos);
}

// A fresh directory under the test's temporary directory, removed when the test passed (kept
// for a look at the header and driver when it failed).
class TempDirectory {
 public:
  TempDirectory() {
    std::string pattern = ::testing::TempDir() + "/firmware_header_XXXXXX";
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~TempDirectory() {
    if (!path_.empty() && !::testing::Test::HasFailure()) {
      std::error_code ignored;
      std::filesystem::remove_all(path_, ignored);
    }
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Runs a shell command with its output in `log`; true on exit status 0.
bool RunShell(const std::string& command, const std::string& log) {
  return std::system((command + " > '" + log + "' 2>&1").c_str()) == 0;
}

// One raw sample of the file: its IMU's index into the results and its counts as recorded.
struct Row {
  int k = 0;
  Eigen::Vector3d raw;
};

std::vector<Row> RowsOf(const SampleTable& table, const std::vector<ImuCalibration>& results) {
  std::map<std::string, int> index;
  for (std::size_t k = 0; k < results.size(); ++k) index[results[k].imu] = static_cast<int>(k);
  std::vector<Row> rows;
  for (std::size_t r = 0; r < table.values.size(); ++r) {
    Row row;
    row.k = table.imu.empty() ? 0 : index.at(table.imu_names[table.imu[r]]);
    row.raw = table.values[r];
    rows.push_back(row);
  }
  return rows;
}

std::vector<ImuCalibration> CalibrateAll(const SampleTable& table, const SensorChain& chain) {
  CalibrateOptions options;
  options.firmware = FirmwareOptionsForSensor(chain);
  std::vector<ImuCalibration> results;
  for (const ImuSamples& imu : SplitByImu(table, chain)) {
    SampleCounts counts;
    counts.read = imu.read;
    counts.saturated = imu.saturated;
    results.push_back(CalibrateImu(imu.name, imu.field_ut, counts, options));
  }
  return results;
}

// The reference for ironfit_calibrate: the library's calibration in double precision, for the
// IMUs with a fit (empty for the others). Swap for `ironfit apply`'s output here.
std::vector<std::optional<Eigen::Vector3d>> LibraryReference(
    const SensorChain& chain, const std::vector<ImuCalibration>& results,
    const std::vector<Row>& rows) {
  std::vector<std::optional<Eigen::Vector3d>> reference;
  for (const Row& row : rows) {
    const ImuCalibration& imu = results[row.k];
    if (imu.fit_ok) {
      reference.push_back(imu.fit.calibration.Apply(chain.ToMicrotesla(row.raw)));
    } else {
      reference.push_back(std::nullopt);
    }
  }
  return reference;
}

int16_t ClampToInt16(double counts) {
  return static_cast<int16_t>(std::clamp(counts, -32768.0, 32767.0));
}

// The counts the legacy formula sees: LIS2MDL's output after the chip subtracted the offset
// registers (its datasheet), the register as recorded otherwise.
std::array<int16_t, 3> LegacyInput(const ImuCalibration& imu, const Eigen::Vector3d& raw) {
  std::array<int16_t, 3> counts;
  for (int i = 0; i < 3; ++i) {
    const double registers = imu.firmware ? imu.firmware->offset_registers[i] : 0;
    counts[i] = ClampToInt16(raw[i] - registers);
  }
  return counts;
}

struct DriverSample {
  int k = 0;
  int ok = 0;
  Eigen::Vector3d calibrated_ut;
  std::array<int, 3> legacy{};
  int saturated = 0;
};

struct DriverOutput {
  std::vector<DriverSample> samples;
  std::map<std::string, std::vector<std::vector<double>>> lines;  // Other lines, by their tag.
};

DriverOutput ParseDriverOutput(const std::string& text) {
  DriverOutput output;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "sample") {
      DriverSample s;
      in >> s.k >> s.ok >> s.calibrated_ut[0] >> s.calibrated_ut[1] >> s.calibrated_ut[2] >>
          s.legacy[0] >> s.legacy[1] >> s.legacy[2] >> s.saturated;
      output.samples.push_back(s);
    } else {
      std::vector<double> values;
      double v;
      while (in >> v) values.push_back(v);
      output.lines[tag].push_back(values);
    }
  }
  return output;
}

// Writes the header and the driver into `dir`, compiles the driver with `defines`, runs it on
// the rows (input counts transformed by `raw_for_driver`) and parses what it printed.
bool CompileAndRun(const std::string& dir, const std::string& header, const std::string& defines,
                   const std::vector<Row>& rows, const std::vector<ImuCalibration>& results,
                   const std::function<Eigen::Vector3d(const Row&)>& raw_for_driver,
                   DriverOutput* output) {
  WriteFile(dir + "/cal.h", header);
  WriteFile(dir + "/driver.c", kDriver);
  std::ostringstream input;
  for (const Row& row : rows) {
    const Eigen::Vector3d raw = raw_for_driver(row);
    const std::array<int16_t, 3> legacy = LegacyInput(results[row.k], row.raw);
    input << row.k << " " << raw[0] << " " << raw[1] << " " << raw[2] << " " << legacy[0] << " "
          << legacy[1] << " " << legacy[2] << "\n";
  }
  WriteFile(dir + "/input.txt", input.str());
  const std::string compile = std::string("cc ") + kCFlags + " " + defines + " -o '" + dir +
                              "/driver' '" + dir + "/driver.c'";
  if (!RunShell(compile, dir + "/compile.log")) {
    ADD_FAILURE() << compile << "\n" << Slurp(dir + "/compile.log");
    return false;
  }
  if (!RunShell("'" + dir + "/driver' < '" + dir + "/input.txt'", dir + "/output.txt")) {
    ADD_FAILURE() << "the driver failed:\n" << Slurp(dir + "/output.txt");
    return false;
  }
  *output = ParseDriverOutput(Slurp(dir + "/output.txt"));
  return true;
}

Eigen::Vector3d AsRecorded(const Row& row) { return row.raw; }

// The largest deviation of ironfit_calibrate from the reference, in µT and as a share of its
// float tolerance.
struct Deviation {
  double ut = 0.0;
  double of_tolerance = 0.0;
};

// Every row through the compiled header against the library.
Deviation CheckSamples(const SensorChain& chain, const std::vector<ImuCalibration>& results,
                       const std::vector<Row>& rows, const DriverOutput& output) {
  const std::vector<std::optional<Eigen::Vector3d>> reference =
      LibraryReference(chain, results, rows);
  EXPECT_EQ(output.samples.size(), rows.size());
  Deviation worst;
  for (std::size_t r = 0; r < std::min(rows.size(), output.samples.size()); ++r) {
    const Row& row = rows[r];
    const DriverSample& s = output.samples[r];
    const ImuCalibration& imu = results[row.k];
    if (s.k != row.k) {
      ADD_FAILURE() << "row " << r << " came back as IMU " << s.k;
      continue;
    }
    EXPECT_EQ(s.saturated, chain.IsSaturated(row.raw) ? 1 : 0) << "row " << r;
    if (reference[r]) {
      // A saturated sample is calibrated but flagged not usable, as apply flags it.
      EXPECT_EQ(s.ok, chain.IsSaturated(row.raw) ? 0 : 1) << "row " << r;
      // Float rounding bound: ut_per_count, offset and soft iron are rounded once each, and the
      // product, difference, three products and two sums once each, every error at most 2^-24
      // of the terms' magnitudes Σ_j |S_ij|·(|m_j| + |b_j|): under 7·2^-24 = 3.5·FLT_EPSILON.
      const Calibration& c = imu.fit.calibration;
      const Eigen::Vector3d m_ut = chain.ToMicrotesla(row.raw);
      const Eigen::Vector3d magnitude =
          c.soft_iron.cwiseAbs() * (m_ut.cwiseAbs() + c.offset_ut.cwiseAbs());
      for (int i = 0; i < 3; ++i) {
        const double tolerance = 4 * FLT_EPSILON * magnitude[i];
        const double deviation = std::abs(s.calibrated_ut[i] - (*reference[r])[i]);
        EXPECT_LE(deviation, tolerance) << "row " << r << " axis " << i;
        worst.ut = std::max(worst.ut, deviation);
        worst.of_tolerance = std::max(worst.of_tolerance, deviation / tolerance);
      }
    } else {
      EXPECT_EQ(s.ok, 0) << "row " << r;
      EXPECT_EQ(s.calibrated_ut, Eigen::Vector3d::Zero()) << "row " << r;
    }
    // The legacy line against the formula as ironfit implements it, to the last bit.
    std::array<int16_t, 3> expected_legacy = {0, 0, 0};
    if (imu.firmware) {
      expected_legacy = ApplyFirmwareFormula(imu.firmware->constants, LegacyInput(imu, row.raw));
    }
    for (int i = 0; i < 3; ++i) EXPECT_EQ(s.legacy[i], expected_legacy[i]) << "row " << r;
  }
  return worst;
}

// The constants as the C compiler read them are exactly the floats of the library's values.
// With IRONFIT_LEGACY_NAMES (legacy_names), the short names hold the same values.
void CheckConstants(const SensorChain& chain, const std::vector<ImuCalibration>& results,
                    const DriverOutput& output, bool legacy_names) {
  const auto& seeds = output.lines.at("legacy");
  EXPECT_EQ(output.lines.count("alias"), legacy_names ? 1u : 0u);
  if (legacy_names && output.lines.count("alias")) {
    EXPECT_EQ(output.lines.at("alias"), seeds);
  }
  const auto& fits = output.lines.at("fit");
  ASSERT_EQ(seeds.size(), results.size());
  ASSERT_EQ(fits.size(), results.size());
  for (std::size_t k = 0; k < results.size(); ++k) {
    const ImuCalibration& imu = results[k];
    const std::vector<double>& seed = seeds[k];
    ASSERT_EQ(seed.size(), 14u);
    EXPECT_EQ(seed[1], imu.firmware ? 1 : 0) << "IMU " << k;
    if (imu.firmware) {
      const FirmwareConstants& c = imu.firmware->constants;
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(static_cast<float>(seed[2 + 3 * i]), c.offset[i]) << "IMU " << k;
        EXPECT_EQ(static_cast<float>(seed[3 + 3 * i]), c.scale[i]) << "IMU " << k;
        EXPECT_EQ(static_cast<float>(seed[4 + 3 * i]), c.factor[i]) << "IMU " << k;
      }
      EXPECT_EQ(static_cast<float>(seed[11]), c.avg);
      EXPECT_EQ(static_cast<float>(seed[12]), imu.firmware->avg_adjusted);
      EXPECT_EQ(static_cast<float>(seed[13]), c.sensitivity);
    } else {
      EXPECT_EQ(seed[11], 0.0) << "avg 0: the formula gives 0 for an IMU without constants";
    }
    const std::vector<double>& fit = fits[k];
    ASSERT_EQ(fit.size(), 3u + 3 * 5);
    EXPECT_EQ(fit[1], imu.fit_ok ? 1 : 0) << "IMU " << k;
    if (!imu.fit_ok) continue;
    const Calibration& c = imu.fit.calibration;
    EXPECT_EQ(static_cast<float>(fit[2]), static_cast<float>(c.radius_ut));
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(static_cast<float>(fit[3 + 5 * i]), static_cast<float>(c.offset_ut[i]));
      EXPECT_EQ(static_cast<float>(fit[4 + 5 * i]),
                static_cast<float>(c.offset_ut[i] /
                                   (chain.adjustment()[i] * chain.sensitivity_ut_per_lsb())));
      for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(static_cast<float>(fit[5 + 5 * i + j]), static_cast<float>(c.soft_iron(i, j)));
      }
    }
  }
}

bool IsAscii(const std::string& text) {
  for (const char c : text) {
    if (static_cast<unsigned char>(c) >= 0x80) return false;
  }
  return true;
}

SampleTable CountsTable(const SensorChain& chain, const std::vector<Eigen::Vector3d>& field_ut) {
  SampleTable table;
  for (const Eigen::Vector3d& m : field_ut) table.values.push_back(chain.ToRaw(m).array().round());
  return table;
}

// Appends an IMU's samples (rounded to counts) to a table with an IMU column.
void AddImu(const std::string& name, const SensorChain& chain,
            const std::vector<Eigen::Vector3d>& field_ut, SampleTable* table) {
  const uint32_t index = static_cast<uint32_t>(table->imu_names.size());
  table->imu_names.push_back(name);
  for (const Eigen::Vector3d& m : field_ut) {
    table->values.push_back(chain.ToRaw(m).array().round());
    table->imu.push_back(index);
  }
}

SyntheticSamples Synthetic(const Eigen::Vector3d& offset_ut, const Eigen::Vector3d& axes,
                           const Eigen::Vector3d& rotation_deg, uint64_t seed,
                           Coverage coverage = Coverage::kFull, int samples = 3000) {
  SyntheticOptions o;
  o.samples = samples;
  o.offset_ut = offset_ut;
  o.distortion = DistortionFromAxes(axes, rotation_deg);
  o.coverage = coverage;
  o.seed = seed;
  return MakeSyntheticSamples(o);
}

TEST(FirmwareHeaderTest, WwrRecordingCompilesAndMatchesTheLibrary) {
  const SensorChain chain = MakeChain(SensorModel::kAk8963);
  const std::string path = std::string(IRONFIT_SOURCE_DIR) + "/datasets/wwr-magcal/samples.csv";
  SampleTable table;
  ASSERT_TRUE(ReadSamplesCsvFile(path, CsvOptionsForSensor(chain), &table).ok());
  const std::vector<ImuCalibration> results = CalibrateAll(table, chain);
  ASSERT_EQ(results.size(), 1u);
  ASSERT_TRUE(results[0].fit_ok) << results[0].status.message();
  ASSERT_TRUE(results[0].firmware.has_value());

  std::string header;
  ASSERT_TRUE(FormatFirmwareHeader(path, chain, results, "2025-01-31", &header).ok());
  EXPECT_TRUE(IsAscii(header));
  for (const char* text : {"#define IRONFIT_NUM_IMUS 1",
                           "#include <stdint.h>",
                           "#ifdef IRONFIT_LEGACY_NAMES",
                           "static const float sensitivity = 0.150000006f;",
                           "static const float ironfit_legacy_sensitivity = 0.150000006f;",
                           "static const float ironfit_legacy_offset[IRONFIT_NUM_IMUS][3]",
                           "static const float ironfit_legacy_scale[IRONFIT_NUM_IMUS][3]",
                           "static const float ironfit_legacy_factor[IRONFIT_NUM_IMUS][3]",
                           "static const float ironfit_legacy_avg[IRONFIT_NUM_IMUS]",
                           "static const float ironfit_legacy_avg_adjusted[IRONFIT_NUM_IMUS]",
                           "static const float (*const offset)[3] = ironfit_legacy_offset;",
                           "static const float (*const scale)[3] = ironfit_legacy_scale;",
                           "static const float (*const factor)[3] = ironfit_legacy_factor;",
                           "static const float* const avg = ironfit_legacy_avg;",
                           "static const float* const avg_adjusted = ironfit_legacy_avg_adjusted;",
                           "static inline int ironfit_calibrate(",
                           "ironfit " IRONFIT_VERSION,
                           "ak8963, 16-bit, 0.15 uT/LSB",
                           "2025-01-31",
                           "wwr-magcal/samples.csv"}) {
    EXPECT_NE(header.find(text), std::string::npos) << text;
  }
  // The residual rms in the comment is the report's.
  char rms[64];
  std::snprintf(rms, sizeof(rms), "fit %.3f uT", results[0].fit_residuals.rms_ut);
  EXPECT_NE(header.find(rms), std::string::npos) << rms;
  EXPECT_EQ(header.find("LIS2MDL_OFFSET"), std::string::npos);
  ExpectLegacyWording(header);
  // The short names come only after the #ifdef.
  const std::size_t guard = header.find("#ifdef IRONFIT_LEGACY_NAMES");
  for (const char* name : {"float sensitivity =", "(*const offset)", "(*const scale)",
                           "(*const factor)", "* const avg =", "* const avg_adjusted ="}) {
    EXPECT_GT(header.find(name), guard) << name;
  }

  if (!HaveCommand("cc")) GTEST_SKIP() << "no C compiler 'cc' on PATH (CI installs gcc)";
  TempDirectory dir;
  ASSERT_FALSE(dir.path().empty());
  const std::vector<Row> rows = RowsOf(table, results);
  ASSERT_EQ(rows.size(), 1139u);
  DriverOutput output;
  ASSERT_TRUE(CompileAndRun(dir.path(), header, "", rows, results, AsRecorded, &output));
  const Deviation worst = CheckSamples(chain, results, rows, output);
  CheckConstants(chain, results, output, false);
  std::printf("wwr: largest deviation from the library %.3g uT, %.3f of the float bound\n",
              worst.ut, worst.of_tolerance);
  // The legacy firmware's own line under its short names: the same numbers.
  TempDirectory legacy_dir;
  ASSERT_FALSE(legacy_dir.path().empty());
  DriverOutput legacy;
  ASSERT_TRUE(CompileAndRun(legacy_dir.path(), header, "-DIRONFIT_LEGACY_NAMES", rows, results,
                            AsRecorded, &legacy));
  CheckSamples(chain, results, rows, legacy);
  CheckConstants(chain, results, legacy, true);
}

// Two calibrated IMUs with realistic ASA values, one whose fit fails (samples on a plane: min/max
// and the seed constants only) and one with too few samples for anything, under names that
// need escaping in C.
TEST(FirmwareHeaderTest, SeveralImusWithFailuresAndAwkwardNames) {
  const SensorChain chain = MakeChain(SensorModel::kAk8963, {176, 178, 165});
  const std::vector<std::string> names = {"left", "right */ \"arm\" ?\?/ \\ /* \xC2\xB5\n", "flat",
                                          "few"};
  SampleTable table;
  SyntheticSamples left = Synthetic({25, -40, 12}, {1.1, 1.0, 0.92}, {20, -30, 45}, 1);
  // 1 % saturated: counts pinned at the register's limit on one axis.
  std::vector<Eigen::Vector3d> left_ut = left.field_ut;
  for (std::size_t i = 0; i < left_ut.size(); i += 100) {
    left_ut[i][i % 3] =
        chain.ToMicrotesla(Eigen::Vector3d::Constant(chain.saturation_high()))[i % 3];
  }
  AddImu(names[0], chain, left_ut, &table);
  AddImu(names[1], chain, Synthetic({-60, 15, 80}, {0.95, 1.15, 1.0}, {-10, 40, 5}, 2).field_ut,
         &table);
  AddImu(names[2], chain,
         Synthetic({5, 5, 5}, {1.05, 1.0, 0.97}, {30, 20, 10}, 3, Coverage::kPlane).field_ut,
         &table);
  AddImu(names[3], chain,
         Synthetic({5, 5, 5}, {1, 1, 1}, {0, 0, 0}, 4, Coverage::kFull, 4).field_ut, &table);
  const std::vector<ImuCalibration> results = CalibrateAll(table, chain);
  ASSERT_EQ(results.size(), 4u);
  for (std::size_t k = 0; k < results.size(); ++k) ASSERT_EQ(results[k].imu, names[k]);
  ASSERT_TRUE(results[0].fit_ok) << results[0].status.message();
  ASSERT_GT(results[0].samples.saturated, 0u);
  ASSERT_TRUE(results[1].fit_ok) << results[1].status.message();
  ASSERT_FALSE(results[2].fit_ok) << "samples on a plane must not determine the full fit";
  ASSERT_TRUE(results[2].minmax_ok && results[2].firmware.has_value());
  ASSERT_FALSE(results[3].minmax_ok);
  ASSERT_FALSE(results[3].firmware.has_value());

  std::string header;
  ASSERT_TRUE(FormatFirmwareHeader("two imus.csv", chain, results, "today", &header).ok());
  EXPECT_TRUE(IsAscii(header));
  EXPECT_NE(header.find("#define IRONFIT_NUM_IMUS 4"), std::string::npos);
  EXPECT_NE(header.find("static const int ironfit_fit_ok[IRONFIT_NUM_IMUS] = {1, 1, 0, 0};"),
            std::string::npos);
  EXPECT_NE(header.find("static const int ironfit_legacy_ok[IRONFIT_NUM_IMUS] = {1, 1, 1, 0};"),
            std::string::npos);
  EXPECT_NE(header.find("NO FULL FIT: " + results[2].status.message().substr(0, 20)),
            std::string::npos);
  EXPECT_NE(header.find("NO LEGACY FORMULA CONSTANTS"), std::string::npos);
  ExpectLegacyWording(header);

  if (!HaveCommand("cc")) GTEST_SKIP() << "no C compiler 'cc' on PATH (CI installs gcc)";
  TempDirectory dir;
  ASSERT_FALSE(dir.path().empty());
  const std::vector<Row> rows = RowsOf(table, results);
  DriverOutput output;
  ASSERT_TRUE(CompileAndRun(dir.path(), header, "-DIRONFIT_LEGACY_NAMES", rows, results, AsRecorded,
                            &output));
  const Deviation worst = CheckSamples(chain, results, rows, output);
  CheckConstants(chain, results, output, true);
  std::printf("4 IMUs: largest deviation from the library %.3g uT, %.3f of the float bound\n",
              worst.ut, worst.of_tolerance);

  // The names come back byte for byte through the C string literals.
  WriteFile(dir.path() + "/names.c",
            "#include <stdio.h>\n#include \"cal.h\"\nint main(void) {\n  for (int k = 0; k < "
            "IRONFIT_NUM_IMUS; ++k) printf(\"%s|\", ironfit_imu_names[k]);\n  return 0;\n}\n");
  ASSERT_TRUE(RunShell(
      std::string("cc ") + kCFlags + " -o '" + dir.path() + "/names' '" + dir.path() + "/names.c'",
      dir.path() + "/names.log"))
      << Slurp(dir.path() + "/names.log");
  ASSERT_TRUE(RunShell("'" + dir.path() + "/names'", dir.path() + "/names.txt"));
  std::string expected_names;
  for (const std::string& name : names) expected_names += name + "|";
  EXPECT_EQ(Slurp(dir.path() + "/names.txt"), expected_names);

  // Firmware with its own short names compiles with the header as it comes; C++ firmware too.
  WriteFile(dir.path() + "/colliding.c", kCollidingDriver);
  EXPECT_TRUE(RunShell(std::string("cc ") + kCFlags + " -c -o '" + dir.path() + "/colliding.o' '" +
                           dir.path() + "/colliding.c'",
                       dir.path() + "/colliding.log"))
      << Slurp(dir.path() + "/colliding.log");
  WriteFile(dir.path() + "/user_names.c", kUserNamesDriver);
  const std::string issue_flags =
      " -std=c99 -Wall -Wextra -Werror -pedantic -c -o /dev/null '" + dir.path() + "/user_names.c'";
  EXPECT_TRUE(RunShell("cc" + issue_flags, dir.path() + "/user_names.log"))
      << Slurp(dir.path() + "/user_names.log");
  // The check can fail: with the short names asked for, `scale` and `offset` collide.
  EXPECT_FALSE(
      RunShell("cc -DIRONFIT_LEGACY_NAMES" + issue_flags, dir.path() + "/user_names_legacy.log"));
  EXPECT_NE(Slurp(dir.path() + "/user_names_legacy.log").find("scale"), std::string::npos);
  if (HaveCommand("c++")) {
    WriteFile(dir.path() + "/driver.cc", kCxxDriver);
    EXPECT_TRUE(RunShell("c++ -std=c++11 -Wall -Wextra -Werror -pedantic -fsyntax-only '" +
                             dir.path() + "/driver.cc'",
                         dir.path() + "/cxx.log"))
        << Slurp(dir.path() + "/cxx.log");
  }
}

// LIS2MDL: the legacy formula runs on the chip's output after it subtracted the offset
// registers, the registers are the fit's hard-iron offset in two's complement output counts
// (the min/max centre beside them, for comparison), and ironfit_calibrate gives the same result
// from the chip's output once IRONFIT_OFFSET_REGISTERS_WRITTEN says they were written.
TEST(FirmwareHeaderTest, Lis2mdlOffsetRegisters) {
  const SensorChain chain = MakeChain(SensorModel::kLis2mdl);
  // A hard iron of hundreds of µT, negative on y: the registers' high bytes and sign matter.
  const SyntheticSamples data = Synthetic({310, -455, 12}, {1.08, 0.95, 1.0}, {15, 25, -35}, 7);
  SampleTable table = CountsTable(chain, data.field_ut);
  const std::vector<ImuCalibration> results = CalibrateAll(table, chain);
  ASSERT_EQ(results.size(), 1u);
  ASSERT_TRUE(results[0].fit_ok) << results[0].status.message();
  ASSERT_TRUE(results[0].firmware.has_value());
  // The centre of the counts' range, found here without the library.
  Eigen::Vector3d raw_min = table.values[0], raw_max = table.values[0];
  for (const Eigen::Vector3d& raw : table.values) {
    raw_min = raw_min.cwiseMin(raw);
    raw_max = raw_max.cwiseMax(raw);
  }
  std::array<int, 3> centre;
  for (int i = 0; i < 3; ++i)
    centre[i] = static_cast<int>(std::round((raw_min[i] + raw_max[i]) / 2));
  ASSERT_LT(centre[1], -256) << "the test needs a negative offset beyond one byte";
  // The fit's offset in output counts (LIS2MDL datasheet table 2: 1.5 mG = 0.15 µT per LSB).
  std::array<int, 3> fit_counts;
  for (int i = 0; i < 3; ++i) {
    fit_counts[i] = static_cast<int>(std::round(results[0].fit.calibration.offset_ut[i] / 0.15));
  }
  // The rotated soft iron and the noisy extremes put the min/max centre off the fit's offset by
  // counts: the registers must say which they hold.
  ASSERT_NE(fit_counts, centre) << "the test needs the two offsets apart";

  std::string header;
  ASSERT_TRUE(FormatFirmwareHeader("lis.csv", chain, results, "today", &header).ok());
  EXPECT_NE(header.find("#define IRONFIT_LIS2MDL_OFFSET_X_REG_L 0x45"), std::string::npos);
  EXPECT_NE(header.find("#define IRONFIT_LIS2MDL_OFFSET_Z_REG_H 0x4A"), std::string::npos);
  EXPECT_NE(header.find("DS12144"), std::string::npos);

  if (!HaveCommand("cc")) GTEST_SKIP() << "no C compiler 'cc' on PATH (CI installs gcc)";
  TempDirectory dir;
  ASSERT_FALSE(dir.path().empty());
  const std::vector<Row> rows = RowsOf(table, results);
  DriverOutput output;
  ASSERT_TRUE(CompileAndRun(dir.path(), header, "", rows, results, AsRecorded, &output));
  const Deviation worst = CheckSamples(chain, results, rows, output);
  CheckConstants(chain, results, output, false);
  ExpectLegacyWording(header);
  std::printf("LIS2MDL: largest deviation from the library %.3g uT, %.3f of the float bound\n",
              worst.ut, worst.of_tolerance);

  const std::vector<double>& registers = output.lines.at("registers").at(0);
  ASSERT_EQ(registers.size(), 1u + 3 + 6 + 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(registers[1 + i], fit_counts[i]) << "axis " << i;
    // Low byte first, two's complement.
    const int low = static_cast<int>(registers[4 + 2 * i]);
    const int high = static_cast<int>(registers[5 + 2 * i]);
    EXPECT_EQ(static_cast<int16_t>(static_cast<uint16_t>(low | (high << 8))), fit_counts[i]);
    EXPECT_EQ(registers[10 + i], centre[i]) << "axis " << i;
  }
  // The comment on top says both.
  const auto triple = [](const std::array<int, 3>& v) {
    return std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " + std::to_string(v[2]);
  };
  EXPECT_NE(header.find("fit offset " + triple(fit_counts)), std::string::npos) << header;
  EXPECT_NE(header.find("min/max centre " + triple(centre)), std::string::npos) << header;
  EXPECT_EQ(output.lines.at("addresses").at(0),
            (std::vector<double>{0x45, 0x46, 0x47, 0x48, 0x49, 0x4A}));

  // The chip's output with the registers written, back to the same calibrated field.
  DriverOutput written;
  TempDirectory dir2;
  ASSERT_FALSE(dir2.path().empty());
  ASSERT_TRUE(CompileAndRun(
      dir2.path(), header, "-DIRONFIT_OFFSET_REGISTERS_WRITTEN", rows, results,
      [&](const Row& row) {
        return Eigen::Vector3d(row.raw -
                               Eigen::Vector3d(fit_counts[0], fit_counts[1], fit_counts[2]));
      },
      &written));
  ASSERT_EQ(written.samples.size(), output.samples.size());
  for (std::size_t r = 0; r < output.samples.size(); ++r) {
    // Exactly: the registers are added back as whole counts.
    EXPECT_EQ(written.samples[r].calibrated_ut, output.samples[r].calibrated_ut) << "row " << r;
  }
}

// The text and HTML reports tell a LIS2MDL user to write the fit's offset into the registers,
// and show the min/max centre beside it only for comparison (the issue found them 3 µT apart).
TEST(FirmwareHeaderTest, Lis2mdlReportsShowTheFitRegistersAndTheMinMaxCentre) {
  const SensorChain chain = MakeChain(SensorModel::kLis2mdl);
  const SyntheticSamples data = Synthetic({310, -455, 12}, {1.08, 0.95, 1.0}, {15, 25, -35}, 7);
  const SampleTable table = CountsTable(chain, data.field_ut);
  const std::vector<ImuCalibration> results = CalibrateAll(table, chain);
  ASSERT_EQ(results.size(), 1u);
  ASSERT_TRUE(results[0].fit_ok && results[0].firmware.has_value());
  // Both offsets found here without the library: the fit's in output counts (0.15 µT per LSB,
  // LIS2MDL datasheet table 2) and the centre of the counts' range.
  Eigen::Vector3d raw_min = table.values[0], raw_max = table.values[0];
  for (const Eigen::Vector3d& raw : table.values) {
    raw_min = raw_min.cwiseMin(raw);
    raw_max = raw_max.cwiseMax(raw);
  }
  std::string fit_text, centre_text;
  for (int i = 0; i < 3; ++i) {
    const long fit = std::lround(results[0].fit.calibration.offset_ut[i] / 0.15);
    const long centre = std::lround((raw_min[i] + raw_max[i]) / 2);
    fit_text += (i ? ", " : "") + std::to_string(fit);
    centre_text += (i ? ", " : "") + std::to_string(centre);
  }
  ASSERT_NE(fit_text, centre_text) << "the test needs the two offsets apart";
  const std::string text = FormatTextReport("lis.csv", chain, results);
  EXPECT_NE(text.find("OFFSET_X/Y/Z_REG (fit offset)"), std::string::npos) << text;
  EXPECT_NE(text.find("min/max centre, for comparison"), std::string::npos) << text;
  const std::vector<const std::vector<Eigen::Vector3d>*> no_plots;
  const std::string html = FormatHtmlReport("lis.csv", chain, results, no_plots, "");
  // The notes are wrapped in the text report: compared with runs of white space as one space.
  const auto words = [](const std::string& report) {
    std::istringstream in(report);
    std::string out;
    for (std::string word; in >> word;) out += (out.empty() ? "" : " ") + word;
    return out;
  };
  for (const std::string& report : {words(text), words(html)}) {
    EXPECT_NE(report.find("(0x45-0x4A) = " + fit_text + " counts, the fit"), std::string::npos)
        << report;
    EXPECT_NE(report.find("The min/max centre " + centre_text + " is shown for comparison"),
              std::string::npos)
        << report;
  }
}

TEST(FirmwareHeaderTest, Ak8963HeaderRefusesTheLis2mdlRegisterMacro) {
  if (!HaveCommand("cc")) GTEST_SKIP() << "no C compiler 'cc' on PATH (CI installs gcc)";
  const SensorChain chain = MakeChain(SensorModel::kAk8963);
  const SampleTable table =
      CountsTable(chain, Synthetic({1, 2, 3}, {1, 1, 1}, {0, 0, 0}, 9).field_ut);
  std::string header;
  ASSERT_TRUE(
      FormatFirmwareHeader("a.csv", chain, CalibrateAll(table, chain), "today", &header).ok());
  TempDirectory dir;
  ASSERT_FALSE(dir.path().empty());
  WriteFile(dir.path() + "/cal.h", header);
  WriteFile(dir.path() + "/m.c", "#include \"cal.h\"\nint main(void) { return 0; }\n");
  EXPECT_TRUE(RunShell(std::string("cc ") + kCFlags + " -c -o /dev/null '" + dir.path() + "/m.c'",
                       dir.path() + "/ok.log"));
  EXPECT_FALSE(RunShell(std::string("cc ") + kCFlags +
                            " -DIRONFIT_OFFSET_REGISTERS_WRITTEN -c -o " + "/dev/null '" +
                            dir.path() + "/m.c'",
                        dir.path() + "/error.log"));
  EXPECT_NE(Slurp(dir.path() + "/error.log").find("only the LIS2MDL"), std::string::npos);
}

// Every sensor has a header now (counts of every registry chip, µT for generic input); a run
// without an IMU is still refused and leaves the output as it was.
TEST(FirmwareHeaderTest, EverySensorHasAHeaderAndNoImuIsRefused) {
  for (const SensorSpec& spec : SensorTable()) {
    EXPECT_TRUE(CheckFirmwareHeaderSensor(MakeChain(spec.model)).ok()) << spec.name;
  }
  const SensorChain generic = MakeChain(SensorModel::kGeneric);
  const SampleTable table =
      CountsTable(generic, Synthetic({1, 2, 3}, {1, 1, 1}, {0, 0, 0}, 9).field_ut);
  std::string header;
  ASSERT_TRUE(
      FormatFirmwareHeader("g.csv", generic, CalibrateAll(table, generic), "today", &header).ok());
  EXPECT_NE(header.find("ironfit_calibrate(int k, const float field_ut[3]"), std::string::npos);
  EXPECT_EQ(header.find("ironfit_raw_t"), std::string::npos) << "µT input has no raw type";
  EXPECT_EQ(header.find("ironfit_legacy_"), std::string::npos);
  header = "untouched";
  EXPECT_EQ(FormatFirmwareHeader("g.csv", generic, {}, "today", &header).code(),
            Status::Code::kBadInput);
  EXPECT_EQ(header, "untouched");
  EXPECT_EQ(
      FormatFirmwareHeader("g.csv", MakeChain(SensorModel::kAk8963), {}, "today", &header).code(),
      Status::Code::kBadInput);
  EXPECT_EQ(header, "untouched");
}

// ---- Every chip, end to end: `ironfit synth`, `ironfit fit --header`, `ironfit apply` ----------

// One run of the chain test: the flags synth and fit take, and the registry row they name.
struct ChipCase {
  std::string label;  // The test's name: "ak8963", "lis3mdl_16g", ...
  std::string flags;  // "--sensor=lis3mdl --sensor_range=16"
  std::string sensor;
};

std::ostream& operator<<(std::ostream& out, const ChipCase& c) { return out << c.flags; }

// Every row of the registry (so a new chip is tested without a new line here), and settings
// beyond a chip's default: the header must carry the scale of the range used.
std::vector<ChipCase> ChipCases() {
  std::vector<ChipCase> cases;
  for (const SensorSpec& spec : SensorTable()) {
    cases.push_back({spec.name, std::string("--sensor=") + spec.name, spec.name});
  }
  cases.push_back({"ak8963_asa", "--sensor=ak8963 --asa=176,178,165", "ak8963"});
  cases.push_back({"ak8963_14bit", "--sensor=ak8963 --ak8963_bits=14", "ak8963"});
  cases.push_back({"ak8975_asa", "--sensor=ak8975 --asa=120,140,200", "ak8975"});
  cases.push_back({"lis3mdl_16g", "--sensor=lis3mdl --sensor_range=16", "lis3mdl"});
  cases.push_back({"lsm9ds1_8g", "--sensor=lsm9ds1 --sensor_range=8", "lsm9ds1"});
  cases.push_back({"hmc5883l_8g", "--sensor=hmc5883l --sensor_range=8.1", "hmc5883l"});
  cases.push_back({"qmc5883l_8g", "--sensor=qmc5883l --sensor_range=8", "qmc5883l"});
  return cases;
}

// Reads the samples CSV as synth writes it (a header line, then x,y,z first on each row),
// calibrates each row with IMU 0 and prints "ok saturated cx cy cz".
constexpr char kCountsCsvDriver[] = R"(#include <stdio.h>
#include "cal.h"

int main(void) {
  char line[512];
  if (!fgets(line, sizeof line, stdin)) return 1;
  while (fgets(line, sizeof line, stdin)) {
    long x, y, z;
    if (sscanf(line, "%ld,%ld,%ld", &x, &y, &z) != 3) return 2;
    const ironfit_raw_t raw[3] = {(ironfit_raw_t)x, (ironfit_raw_t)y, (ironfit_raw_t)z};
    float calibrated_ut[3];
    const int ok = ironfit_calibrate(0, raw, calibrated_ut);
    printf("%d %d %.9g %.9g %.9g\n", ok, ironfit_saturated(raw), (double)calibrated_ut[0],
           (double)calibrated_ut[1], (double)calibrated_ut[2]);
  }
  return 0;
}
)";

// The same for µT input (generic): the values as floats, times the header's µT per unit.
constexpr char kFieldCsvDriver[] = R"(#include <stdio.h>
#include "cal.h"

int main(void) {
  char line[512];
  if (!fgets(line, sizeof line, stdin)) return 1;
  while (fgets(line, sizeof line, stdin)) {
    float v[3];
    if (sscanf(line, "%f,%f,%f", &v[0], &v[1], &v[2]) != 3) return 2;
    const float field_ut[3] = {v[0] * ironfit_ut_per_input_unit, v[1] * ironfit_ut_per_input_unit,
                               v[2] * ironfit_ut_per_input_unit};
    float calibrated_ut[3];
    const int ok = ironfit_calibrate(0, field_ut, calibrated_ut);
    printf("%d 0 %.9g %.9g %.9g\n", ok, (double)calibrated_ut[0], (double)calibrated_ut[1],
           (double)calibrated_ut[2]);
  }
  return 0;
}
)";

// The comma-separated fields of a line, an empty last one (apply's cal_flag) included.
std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1) {
    fields.push_back(line.substr(start, comma - start));
  }
  fields.push_back(line.substr(start));
  return fields;
}

std::vector<std::string> TextLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The header's textual promises for the chip: its macro, the legacy constants only where that
// firmware exists, and the raw type that holds every code (µT in for generic input).
void ExpectChipHeader(const std::string& header, const ChipCase& c, const SensorSpec& spec) {
  EXPECT_TRUE(IsAscii(header));
  ExpectLegacyWording(header);
  std::string name = c.sensor;
  for (char& ch : name) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  EXPECT_NE(header.find("#define IRONFIT_SENSOR_" + name + " 1"), std::string::npos) << name;
  const bool legacy_chip =
      spec.model == SensorModel::kAk8963 || spec.model == SensorModel::kLis2mdl;
  EXPECT_EQ(header.find("ironfit_legacy_offset") != std::string::npos, legacy_chip);
  if (spec.model == SensorModel::kGeneric) {
    EXPECT_NE(header.find("ironfit_calibrate(int k, const float field_ut[3]"), std::string::npos);
    return;
  }
  const bool wide = spec.ranges[0].min_raw < -32768 || spec.ranges[0].max_raw > 32767;
  EXPECT_NE(header.find(wide ? "typedef int32_t ironfit_raw_t;" : "typedef int16_t ironfit_raw_t;"),
            std::string::npos);
}

// Compiles the driver with the header in `dir`: with the issue's flags exactly, then with the
// stricter set firmware builds use; runs it on the samples file into dir/out.txt.
bool CompileAndRunOnCsv(const std::string& dir, const std::string& header, const char* driver,
                        const std::string& samples) {
  WriteFile(dir + "/cal.h", header);
  WriteFile(dir + "/driver.c", driver);
  const std::string source = " '" + dir + "/driver.c'";
  if (!RunShell("cc -std=c99 -Wall -Wextra -Werror -pedantic -c -o /dev/null" + source,
                dir + "/issue_flags.log")) {
    ADD_FAILURE() << Slurp(dir + "/issue_flags.log");
    return false;
  }
  if (!RunShell(std::string("cc ") + kCFlags + " -o '" + dir + "/driver'" + source,
                dir + "/compile.log")) {
    ADD_FAILURE() << Slurp(dir + "/compile.log");
    return false;
  }
  if (!RunShell("'" + dir + "/driver' < '" + samples + "'", dir + "/out.txt")) {
    ADD_FAILURE() << "the driver failed: " << Slurp(dir + "/out.txt");
    return false;
  }
  return true;
}

class FirmwareHeaderChipTest : public ::testing::TestWithParam<ChipCase> {};

// The header of `ironfit fit --header` for the chip's counts, compiled as firmware compiles it,
// gives what `ironfit apply` writes for every row of the same file: the calibrated field to
// float rounding, and "not usable" (0) exactly on the rows apply flags saturated.
TEST_P(FirmwareHeaderChipTest, CompiledHeaderGivesWhatApplyWrites) {
  const ChipCase& c = GetParam();
  const SensorSpec* spec = FindSensor(c.sensor);
  ASSERT_NE(spec, nullptr) << c.sensor;
  const bool counts = spec->model != SensorModel::kGeneric;
  const std::string samples = TempPath("samples.csv");
  const std::string json = TempPath("cal.json");
  const std::string header_path = TempPath("cal.h");
  const std::string applied = TempPath("applied.csv");
  // Saturated rows (counts sensors) and spikes, so that both of apply's flags occur.
  CliRun run =
      RunIronfit("synth " + c.flags + " --samples=1500 --axis_scales=1.08,1,0.93 " +
                     "--rotation_deg=20,-30,45 --outlier_fraction=0.01 " +
                     (counts ? "--saturated_fraction=0.02 " : "") + "--seed=11 --output=" + samples,
                 "synth");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  run = RunIronfit(
      "fit " + c.flags + " --json=" + json + " --header=" + header_path + " " + samples, "fit");
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  run = RunIronfit("apply --calibration=" + json + " --output=" + applied + " " + samples, "apply");
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  const std::string header = Slurp(header_path);
  ExpectChipHeader(header, c, *spec);

  if (!HaveCommand("cc")) IRONFIT_SKIP_OR_FAIL_IN_CI("no C compiler 'cc' on PATH");
  TempDirectory dir;
  ASSERT_FALSE(dir.path().empty());
  ASSERT_TRUE(
      CompileAndRunOnCsv(dir.path(), header, counts ? kCountsCsvDriver : kFieldCsvDriver, samples));

  const nlohmann::json cal = nlohmann::json::parse(Slurp(json));
  const nlohmann::json& fit = cal["imus"][0]["fit"];
  const nlohmann::json& sensor = cal["sensor"];
  Eigen::Vector3d ut_per_count;
  for (int j = 0; j < 3; ++j) {
    // The file has an adjustment only for a chip with a fuse ROM (1 otherwise).
    const double adjustment =
        sensor.contains("adjustment") ? sensor["adjustment"][j].get<double>() : 1.0;
    ut_per_count[j] = counts ? sensor["sensitivity_ut_per_lsb"].get<double>() * adjustment
                             : sensor["input_scale_ut_per_unit"].get<double>();
  }
  const std::vector<std::string> rows = TextLines(Slurp(applied));
  const std::vector<std::string> printed = TextLines(Slurp(dir.path() + "/out.txt"));
  ASSERT_EQ(printed.size() + 1, rows.size());
  std::size_t saturated = 0, outliers = 0;
  double worst = 0.0;
  for (std::size_t r = 0; r < printed.size(); ++r) {
    const std::vector<std::string> f = CsvFields(rows[r + 1]);
    ASSERT_GE(f.size(), 8u) << rows[r + 1];
    const std::string& flag = f.back();
    std::istringstream c_line(printed[r]);
    int ok = -1, c_saturated = -1;
    Eigen::Vector3d c_ut;
    ASSERT_TRUE(c_line >> ok >> c_saturated >> c_ut[0] >> c_ut[1] >> c_ut[2]) << printed[r];
    saturated += flag == "saturated";
    outliers += flag == "outlier";
    // Only the counts can say saturated here: synth writes no HOFL or OVL column.
    EXPECT_EQ(c_saturated, flag == "saturated" ? 1 : 0) << "line " << r + 2;
    EXPECT_EQ(ok, flag == "saturated" ? 0 : 1) << "line " << r + 2;
    for (int i = 0; i < 3; ++i) {
      // Float rounding: the header's ut_per_count, offset and soft iron are each rounded once,
      // and the product, difference, three products and two sums once each (the counts and
      // their integer zero-field subtraction are exact below 2^24; a µT input's float parse is
      // one more rounding): each error at most 2^-24 of Σ_j |S_ij|·(|m_j| + |b_j|), 8 of them,
      // under 4·FLT_EPSILON of it. apply prints 6 decimals: 5e-7 µT more.
      double magnitude = 0.0;
      for (int j = 0; j < 3; ++j) {
        const double m_ut = (std::stod(f[j]) - spec->centre_counts) * ut_per_count[j];
        magnitude += std::abs(fit["soft_iron"][i][j].get<double>()) *
                     (std::abs(m_ut) + std::abs(fit["offset_ut"][j].get<double>()));
      }
      const double tolerance = 4 * FLT_EPSILON * magnitude + 5e-7;
      const double deviation = std::abs(c_ut[i] - std::stod(f[f.size() - 5 + i]));
      EXPECT_LE(deviation, tolerance) << "line " << r + 2 << " axis " << i;
      worst = std::max(worst, deviation / tolerance);
    }
  }
  // The file exercised both flags (synth's fractions) where the chip can saturate.
  EXPECT_GT(outliers, 0u);
  if (counts) {
    EXPECT_GT(saturated, 0u);
  }
  std::printf("%s: %zu rows, largest deviation from apply %.3f of the float bound\n",
              c.label.c_str(), printed.size(), worst);
}

INSTANTIATE_TEST_SUITE_P(EveryChip, FirmwareHeaderChipTest, ::testing::ValuesIn(ChipCases()),
                         [](const ::testing::TestParamInfo<ChipCase>& info) {
                           return info.param.label;
                         });

TEST(FirmwareHeaderTest, FormatUtcDate) {
  EXPECT_EQ(FormatUtcDate(0), "1970-01-01 00:00:00 UTC");
  EXPECT_EQ(FormatUtcDate(1738326896), "2025-01-31 12:34:56 UTC");
}

}  // namespace
}  // namespace ironfit
