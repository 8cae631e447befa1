#include "sensors/sensor_registry.h"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace ironfit {
namespace {

// Register extremes of the output formats.
constexpr double kInt16Min = -32768;
constexpr double kInt16Max = 32767;
constexpr double kInt24Min = -8388608;  // RM3100: 24-bit two's complement.
constexpr double kInt24Max = 8388607;

// A plain int16 output at `lsb_per_gauss`, clipping at the register's extremes.
SensorRange Int16Range(double full_scale_gauss, double lsb_per_gauss) {
  return {"", full_scale_gauss, 100.0 / lsb_per_gauss, kInt16Min, kInt16Max, kInt16Min, kInt16Max};
}

// HMC5883L: 12-bit output -2048..2047 at every gain, and -4096 on overflow (below).
SensorRange HmcRange(double full_scale_gauss, double lsb_per_gauss) {
  return {"", full_scale_gauss, 100.0 / lsb_per_gauss, -4096, 2047, -2048, 2047};
}

const char* const kXyz = "x, y, z";

void AddGenericAk8963Lis2mdl(std::vector<SensorSpec>* table) {
  table->push_back({SensorModel::kGeneric,
                    "generic",
                    {},
                    "",
                    {},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kNone,
                    false,
                    kXyz,
                    "-",
                    "values already in a unit of field: --input_scale gives µT per unit"});
  // AK8963 datasheet (AKM MS1356-E-02) 8.3.5-8.3.6 HXL..HZH: 16-bit output -32760..32760 at
  // 0.15 µT/LSB, 14-bit -8190..8190 at 0.6 µT/LSB, ±4912 µT; 8.3.6 ST2 HOFL (bit 3); 8.3.11
  // ASA and (ASA + 128) / 256. Linux iio ak8975.c agrees (range 8190 at 14 bits, 4912/8190).
  // Power-on CNTL1 is 00H, 14-bit; ironfit defaults to 16-bit, what MPU-9250 drivers set.
  table->push_back(
      {SensorModel::kAk8963,
       "ak8963",
       {{"mpu9250", "the MPU-9250's magnetometer"}, {"mpu9255", "the MPU-9255's magnetometer"}},
       "AK8963",
       {{"16-bit", 49.12, 0.15, kInt16Min, kInt16Max, -32760, 32760},
        {"14-bit", 49.12, 0.6, -8192, 8191, -8190, 8190}},
       0,
       false,
       0,
       0,
       OverflowColumn::kHofl,
       true,
       "HXL..HZH: x, y, z",
       "HOFL (ST2 bit 3); ±32760 (16-bit), ±8190 (14-bit)",
       "AK8963 datasheet 8.3.5, 8.3.6, 8.3.11; Linux iio ak8975.c"});
  // LIS2MDL datasheet (ST DocID027561) table 2: 1.5 mgauss/LSB, ±49.152 gauss, OUTX_L..OUTZ_H
  // int16 (section 8.12-8.14). LSM303AGR's magnetometer is the same die (LSM303AGR table 3).
  table->push_back({SensorModel::kLis2mdl,
                    "lis2mdl",
                    {{"lsm303agr", "the LSM303AGR's magnetometer"}},
                    "LIS2MDL",
                    {{"", 49.152, 0.15, kInt16Min, kInt16Max, kInt16Min, kInt16Max}},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kNone,
                    false,
                    "OUTX..OUTZ: x, y, z",
                    "at the output limits",
                    "LIS2MDL datasheet table 2, 8.12-8.14; LSM303AGR datasheet table 3"});
}

void AddAk8975Ak09916Lis3mdl(std::vector<SensorSpec>* table) {
  // AK8975 datasheet 8.3.4: 13-bit -4096..4095 at 0.3 µT/LSB, ±1229 µT; 8.3.5 ST2 HOFL;
  // 8.3.11 ASA. Linux iio ak8975.c: range 4096, "H is in the range of -4096 to 4095".
  table->push_back({SensorModel::kAk8975,
                    "ak8975",
                    {{"mpu9150", "the MPU-9150's magnetometer"}},
                    "AK8975",
                    {{"", 12.29, 0.3, -4096, 4095, -4096, 4095}},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kHofl,
                    true,
                    "HXL..HZH: x, y, z",
                    "HOFL (ST2 bit 3); -4096, 4095",
                    "AK8975 datasheet 8.3.4, 8.3.5, 8.3.11; Linux iio ak8975.c"});
  // AK09916 datasheet (AKM 015007259-E-00) 9.4.3: -32752..32752 at 0.15 µT/LSB, ±4912 µT;
  // ST2 HOFL (bit 3); no fuse-ROM adjustment. Linux iio ak8975.c: range 32752.
  table->push_back({SensorModel::kAk09916,
                    "ak09916",
                    {{"icm20948", "the ICM-20948's magnetometer"}},
                    "AK09916",
                    {{"", 49.12, 0.15, kInt16Min, kInt16Max, -32752, 32752}},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kHofl,
                    false,
                    "HXL..HZH: x, y, z",
                    "HOFL (ST2 bit 3); ±32752",
                    "AK09916 datasheet 9.4.3; Linux iio ak8975.c"});
  // LIS3MDL datasheet (ST DocID024204) table 2: ±4/8/12/16 gauss at 6842/3421/2281/1711
  // LSB/gauss; CTRL_REG2 FS (7.2) resets to 00, ±4 gauss; int16 OUT_X..OUT_Z (7.7-7.9).
  table->push_back(
      {SensorModel::kLis3mdl,
       "lis3mdl",
       {},
       "LIS3MDL",
       {Int16Range(4, 6842), Int16Range(8, 3421), Int16Range(12, 2281), Int16Range(16, 1711)},
       0,
       true,
       0,
       0,
       OverflowColumn::kNone,
       false,
       "OUT_X..OUT_Z: x, y, z",
       "at the output limits",
       "LIS3MDL datasheet table 2, 7.2, 7.7-7.9"});
}

void AddLsm9ds1HmcQmc(std::vector<SensorSpec>* table) {
  // LSM9DS1 datasheet (ST DocID025715) table 3: magnetic sensitivity 0.14/0.29/0.43/0.58
  // mgauss/LSB at ±4/8/12/16 gauss; CTRL_REG2_M FS resets to ±4 gauss (7.2). The figures are
  // LIS3MDL's 1/6842 .. 1/1711 rounded (0.146, 0.292, 0.438, 0.584 mgauss): ironfit uses the
  // LSM9DS1 datasheet's own numbers.
  table->push_back({SensorModel::kLsm9ds1,
                    "lsm9ds1",
                    {},
                    "LSM9DS1",
                    {Int16Range(4, 1000 / 0.14), Int16Range(8, 1000 / 0.29),
                     Int16Range(12, 1000 / 0.43), Int16Range(16, 1000 / 0.58)},
                    0,
                    true,
                    0,
                    0,
                    OverflowColumn::kNone,
                    false,
                    "OUT_X_M..OUT_Z_M: x, y, z",
                    "at the output limits",
                    "LSM9DS1 datasheet table 3, 8.2 (CTRL_REG2_M)"});
  // HMC5883L datasheet (Honeywell) table 9, gain settings: 1370/1090/820/660/440/390/330/230
  // LSB/gauss at ±0.88/1.3/1.9/2.5/4.0/4.7/5.6/8.1 gauss, output 0xF800..0x07FF (-2048..2047),
  // CRB default 0x20 (1.3 gauss); data output registers: -4096 on ADC overflow or underflow;
  // register order X, Z, Y (03H..08H). ironfit takes the columns by name: a file that holds the
  // registers in their order must name them (x, z, y) or be given --columns.
  table->push_back(
      {SensorModel::kHmc5883l,
       "hmc5883l",
       {},
       "HMC5883L",
       {HmcRange(0.88, 1370), HmcRange(1.3, 1090), HmcRange(1.9, 820), HmcRange(2.5, 660),
        HmcRange(4.0, 440), HmcRange(4.7, 390), HmcRange(5.6, 330), HmcRange(8.1, 230)},
       1,
       true,
       0,
       -4096,
       OverflowColumn::kNone,
       false,
       "registers X, Z, Y; columns named x, y, z",
       "-4096 on the axis",
       "HMC5883L datasheet table 9 (gain), data output registers (-4096)"});
  // QMC5883L datasheet (QST, rev 1.0) table 2 and 9.2.3: RNG ±2 gauss 12000 LSB/gauss, ±8
  // gauss 3000 LSB/gauss, int16 output, control register 09H resets to 00H (±2 gauss); status
  // register 06H bit 1 OVL set when an axis is out of range.
  table->push_back({SensorModel::kQmc5883l,
                    "qmc5883l",
                    {},
                    "QMC5883L",
                    {Int16Range(2, 12000), Int16Range(8, 3000)},
                    0,
                    true,
                    0,
                    0,
                    OverflowColumn::kOvl,
                    false,
                    "00H..05H: x, y, z",
                    "OVL (status 06H bit 1)",
                    "QMC5883L datasheet table 2, 9.2.2 (status 06H), 9.2.3 (control 09H)"});
}

void AddMmcIst(std::vector<SensorSpec>* table) {
  // MMC5983MA datasheet (MEMSIC rev A) table 2 and 8.1: ±8 gauss; 18-bit offset binary,
  // 0..262143, null field 131072, 16384 counts/gauss; 16-bit reading 0..65535, null 32768,
  // 4096 counts/gauss. Saturation at 0 and at full code.
  table->push_back({SensorModel::kMmc5983ma,
                    "mmc5983ma",
                    {},
                    "MMC5983MA",
                    {{"18-bit", 8, 100.0 / 16384, 0, 262143, 0, 262143}},
                    0,
                    false,
                    131072,
                    0,
                    OverflowColumn::kNone,
                    false,
                    "Xout..Zout: x, y, z",
                    "at 0 or 262143",
                    "MMC5983MA datasheet table 2, 8.1"});
  table->push_back({SensorModel::kMmc5983ma16,
                    "mmc5983ma_16bit",
                    {},
                    "MMC5983MA",
                    {{"16-bit", 8, 100.0 / 4096, 0, 65535, 0, 65535}},
                    0,
                    false,
                    32768,
                    0,
                    OverflowColumn::kNone,
                    false,
                    "Xout0..Zout1: x, y, z",
                    "at 0 or 65535",
                    "MMC5983MA datasheet table 2, 8.1 (16-bit reading)"});
  // IST8310 datasheet (iSentek) table 1: 0.3 µT/LSB, ±1600 µT x, y (±2500 µT z); int16
  // registers. ArduPilot AP_Compass_IST8310 discards counts beyond 1600 / 0.3 + 1 = 5334 (x, y)
  // as out of range; ironfit counts a sample saturated from 5334 on, z too (conservative: z
  // beyond 1600 µT is no Earth-field sample).
  table->push_back({SensorModel::kIst8310,
                    "ist8310",
                    {},
                    "IST8310",
                    {{"", 16, 0.3, kInt16Min, kInt16Max, -5334, 5334}},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kNone,
                    false,
                    "DATAX..DATAZ: x, y, z",
                    "from ±5334 (1600 µT) on",
                    "IST8310 datasheet table 1; ArduPilot AP_Compass_IST8310"});
}

void AddBoschRows(std::vector<SensorSpec>* table) {
  // BMM150 datasheet (Bosch BST-BMM150-DS001) table 1: ±1300 µT x, y, ±2500 µT z. Counts here
  // are the compensated output of Bosch's driver in fixed point, 16 LSB/µT (BMM050/BMM150
  // driver bmm050.c, BMM050_compensate_X..Z), -32768 (BMM150_OVERFLOW_OUTPUT) on overflow.
  // Sources disagree: the newer BMM150 SensorAPI divides its int16 result by 16 again (whole
  // µT); give such files --sensitivity_ut=1.
  table->push_back({SensorModel::kBmm150,
                    "bmm150",
                    {},
                    "BMM150",
                    {{"", 13, 1.0 / 16, kInt16Min, kInt16Max, kInt16Min, kInt16Max}},
                    0,
                    false,
                    0,
                    -32768,
                    OverflowColumn::kNone,
                    false,
                    "x, y, z (compensated)",
                    "-32768 on the axis",
                    "BMM150 datasheet table 1; Bosch bmm050.c compensation"});
  // BNO055 datasheet (Bosch BST-BNO055-DS000) 3.6.5.6 and table 3-19: magnetometer data
  // 1 µT = 16 LSB, int16; ±1300 µT x, y (±2500 µT z, table 0-2).
  table->push_back({SensorModel::kBno055,
                    "bno055",
                    {},
                    "BNO055",
                    {{"", 13, 1.0 / 16, kInt16Min, kInt16Max, kInt16Min, kInt16Max}},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kNone,
                    false,
                    "MAG_DATA_X..Z: x, y, z",
                    "at the output limits",
                    "BNO055 datasheet 3.6.5.6, table 3-19"});
}

void AddRm3100Rows(std::vector<SensorSpec>* table) {
  // RM3100 user manual (PNI 1017252 r09) table 3-1: gain 38/75/113 LSB/µT at cycle counts
  // 100/200/300 (200 is the power-on CCX..CCZ), ±800 µT, 24-bit two's complement output.
  // ArduPilot AP_Compass_RM3100: GAIN_CC100 38, GAIN_CC200 75. The cycle count is no full scale
  // in gauss, so each is a row: rm3100 (200), rm3100_cc100, rm3100_cc300.
  const auto rm3100 = [](double lsb_per_ut) {
    return SensorRange{"", 8, 1.0 / lsb_per_ut, kInt24Min, kInt24Max, kInt24Min, kInt24Max};
  };
  const char* const rm3100_order = "MX..MZ: x, y, z";
  const char* const rm3100_source = "RM3100 user manual table 3-1; ArduPilot AP_Compass_RM3100";
  table->push_back({SensorModel::kRm3100,
                    "rm3100",
                    {},
                    "RM3100",
                    {rm3100(75)},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kNone,
                    false,
                    rm3100_order,
                    "at the output limits",
                    rm3100_source});
  table->push_back({SensorModel::kRm3100Cc100,
                    "rm3100_cc100",
                    {},
                    "RM3100",
                    {rm3100(38)},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kNone,
                    false,
                    rm3100_order,
                    "at the output limits",
                    rm3100_source});
  table->push_back({SensorModel::kRm3100Cc300,
                    "rm3100_cc300",
                    {},
                    "RM3100",
                    {rm3100(113)},
                    0,
                    false,
                    0,
                    0,
                    OverflowColumn::kNone,
                    false,
                    rm3100_order,
                    "at the output limits",
                    rm3100_source});
}

std::vector<SensorSpec> MakeTable() {
  std::vector<SensorSpec> table;
  AddGenericAk8963Lis2mdl(&table);
  AddAk8975Ak09916Lis3mdl(&table);
  AddLsm9ds1HmcQmc(&table);
  AddMmcIst(&table);
  AddBoschRows(&table);
  AddRm3100Rows(&table);
  return table;
}

std::string Lower(const std::string& text) {
  std::string lower = text;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower;
}

// Levenshtein distance, written here because the names are few and short: no library in the
// project's dependencies offers it.
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> previous(b.size() + 1);
  std::vector<std::size_t> current(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

}  // namespace

const std::vector<SensorSpec>& SensorTable() {
  static const std::vector<SensorSpec> table = MakeTable();
  return table;
}

const SensorSpec& SensorSpecFor(SensorModel model) {
  for (const SensorSpec& spec : SensorTable()) {
    if (spec.model == model) return spec;
  }
  return SensorTable().front();  // Unreachable: the registry test checks every model has a row.
}

const SensorSpec* FindSensor(const std::string& name, const SensorAlias** alias) {
  const std::string lower = Lower(name);
  for (const SensorSpec& spec : SensorTable()) {
    if (lower == spec.name) {
      if (alias != nullptr) *alias = nullptr;
      return &spec;
    }
    for (const SensorAlias& candidate : spec.aliases) {
      if (lower == candidate.name) {
        if (alias != nullptr) *alias = &candidate;
        return &spec;
      }
    }
  }
  return nullptr;
}

std::string KnownSensorNames() {
  std::string names;
  for (const SensorSpec& spec : SensorTable()) {
    names += (names.empty() ? "" : ", ") + std::string(spec.name);
    std::string aliases;
    for (const SensorAlias& alias : spec.aliases) {
      aliases += (aliases.empty() ? "" : ", ") + std::string(alias.name);
    }
    if (!aliases.empty()) names += " (" + aliases + ")";
  }
  return names;
}

std::string SuggestSensorName(const std::string& name) {
  const std::string lower = Lower(name);
  std::string best;
  std::size_t best_distance = 3;  // A typo is at most two edits, or a missing suffix.
  auto consider = [&](const std::string& candidate) {
    std::size_t distance = EditDistance(lower, candidate);
    // "hmc5883" for "hmc5883l", "mmc5983" for "mmc5983ma": a prefix of 5 or more characters.
    if (lower.size() >= 5 && candidate.compare(0, lower.size(), lower) == 0) distance = 1;
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  };
  for (const SensorSpec& spec : SensorTable()) {
    consider(spec.name);
    for (const SensorAlias& alias : spec.aliases) consider(alias.name);
  }
  return best;
}

std::string RangeList(const SensorSpec& spec) {
  std::ostringstream out;
  for (std::size_t i = 0; i < spec.ranges.size(); ++i) {
    out << (i == 0 ? "" : ", ") << spec.ranges[i].full_scale_gauss;
  }
  return out.str();
}

}  // namespace ironfit
