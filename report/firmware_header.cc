#include "report/firmware_header.h"

#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <sstream>

namespace ironfit {
namespace {

// Register addresses of the LIS2MDL's hard-iron offset, low byte first, in address order.
constexpr int kLis2mdlOffsetRegisterBase = 0x45;
constexpr const char* kLis2mdlOffsetRegisterNames[6] = {"OFFSET_X_REG_L", "OFFSET_X_REG_H",
                                                        "OFFSET_Y_REG_L", "OFFSET_Y_REG_H",
                                                        "OFFSET_Z_REG_L", "OFFSET_Z_REG_H"};

// Comment lines are wrapped here so that the header reads well beside the firmware's code.
constexpr std::size_t kCommentColumns = 96;

std::string Printf(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Printf(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

bool FiniteAsFloat(double value) { return std::isfinite(static_cast<float>(value)); }

// A C float constant that reads back as exactly static_cast<float>(value): 9 significant
// digits always round-trip a float. "5" needs a point before the suffix ("5f" is not C).
// Callers check FiniteAsFloat first; a non-finite value never becomes "inff".
std::string FloatLiteral(double value) {
  const float f = static_cast<float>(value);
  if (!std::isfinite(f)) return "0.0f";
  std::string text = Printf("%.9g", static_cast<double>(f));
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text + "f";
}

// Text from users (file names, IMU names, messages) inside a /* */ comment: ASCII only, because
// some embedded toolchains reject other bytes; no "*/" or "/*" (the first ends the comment,
// the second is an error under -Wall -Werror), no "??" (C99 trigraphs, "??/" is a backslash)
// and no control characters (a newline would leave the comment's layout).
std::string CommentText(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const char next = i + 1 < text.size() ? text[i + 1] : '\0';
    if (text.compare(i, 2, "\xC2\xB5") == 0) {  // µ
      out += 'u';
      ++i;
    } else if (text.compare(i, 2, "\xC3\x97") == 0) {  // ×
      out += 'x';
      ++i;
    } else if (c < 0x20 || c == 0x7F) {
      out += ' ';
    } else if (c >= 0x80) {
      out += '_';
    } else if ((c == '*' && next == '/') || (c == '/' && next == '*') ||
               (c == '?' && next == '?')) {
      out += static_cast<char>(c);
      out += ' ';
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

// A C string literal holding `text` byte for byte. Octal escapes take at most three digits, so
// unlike \x they cannot swallow the characters that follow; '?' is escaped against trigraphs.
std::string CStringLiteral(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\' || c == '?') {
      out += '\\';
      out += ch;
    } else if (c >= 0x20 && c < 0x7F) {
      out += ch;
    } else {
      out += Printf("\\%03o", c);
    }
  }
  return out + "\"";
}

// Joins words that a wrapped comment line must not separate, such as "2.05 uT (4.2 %)";
// CommentText turns it into a space.
constexpr char kGlue = '\x1F';

// Appends `text` to a block comment as " * " lines wrapped at kCommentColumns, the first line
// after `lead` and the others indented by `indent` spaces.
void AppendWrapped(const std::string& lead, const std::string& text, std::size_t indent,
                   std::ostringstream* out) {
  std::istringstream words(text);
  std::string line = " * " + CommentText(lead);
  const std::size_t line_start = line.size();
  std::string word;
  bool first = true;
  while (words >> word) {
    word = CommentText(word);
    const bool line_empty = line.size() == line_start;
    if (!line_empty && line.size() + 1 + word.size() > kCommentColumns) {
      *out << line << "\n";
      line = " * " + std::string(indent, ' ');
      first = true;
    }
    if (!first) line += ' ';
    line += word;
    first = false;
  }
  *out << line << "\n";
}

std::string Row3(const Eigen::Vector3d& v) {
  return "{" + FloatLiteral(v[0]) + ", " + FloatLiteral(v[1]) + ", " + FloatLiteral(v[2]) + "}";
}

std::string Row3(const std::array<float, 3>& v) { return Row3(Eigen::Vector3d(v[0], v[1], v[2])); }

bool FiniteAsFloat(const Eigen::MatrixXd& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (!FiniteAsFloat(m.data()[i])) return false;
  }
  return true;
}

// What the header can say about one IMU: the checks are made once, so that every section
// agrees on which IMUs have which part.
struct ImuPart {
  const ImuCalibration* imu = nullptr;
  bool fit = false;   // The full fit, all of it finite in float.
  bool seed = false;  // The seed formula's constants, finite and with no zero scale.
  std::string label;  // "IMU 0 "name"", safe in a comment.
};

bool SeedUsable(const FirmwareJudgement& firmware) {
  const FirmwareConstants& c = firmware.constants;
  for (int i = 0; i < 3; ++i) {
    if (!FiniteAsFloat(c.offset[i]) || !FiniteAsFloat(c.scale[i]) || !FiniteAsFloat(c.factor[i]) ||
        c.scale[i] == 0.0f) {
      return false;
    }
  }
  return FiniteAsFloat(c.avg) && FiniteAsFloat(c.sensitivity) &&
         FiniteAsFloat(firmware.avg_adjusted);
}

std::vector<ImuPart> Parts(const std::vector<ImuCalibration>& results) {
  std::vector<ImuPart> parts;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const ImuCalibration& imu = results[k];
    ImuPart part;
    part.imu = &imu;
    const Calibration& c = imu.fit.calibration;
    part.fit = imu.fit_ok && FiniteAsFloat(c.offset_ut) && FiniteAsFloat(c.soft_iron) &&
               FiniteAsFloat(c.radius_ut);
    part.seed = imu.minmax_ok && imu.firmware.has_value() && SeedUsable(*imu.firmware);
    part.label = "IMU " + std::to_string(k) + " \"" + CommentText(imu.imu) + "\"";
    parts.push_back(part);
  }
  return parts;
}

// "label 2.050 uT (4.16 %)", never broken across lines.
std::string Rms(const std::string& label, const ResidualStats& stats) {
  std::string text = label + Printf(" %.3f uT (%.2f %%)", stats.rms_ut, stats.rms_percent);
  for (char& c : text) {
    if (c == ' ') c = kGlue;
  }
  return text;
}

void AppendTopComment(const std::string& source, const SensorChain& chain,
                      const std::vector<ImuPart>& parts, const std::string& date,
                      std::ostringstream* out) {
  *out << "/* Magnetometer calibration for firmware, generated by ironfit " << IRONFIT_VERSION
       << ". Do not edit: run\n * `ironfit fit --header=...` again on a new recording.\n *\n";
  AppendWrapped("source:  ", source, 12, out);
  AppendWrapped("sensor:  ", chain.Describe(), 12, out);
  *out << " * IMUs:    " << parts.size() << "\n";
  AppendWrapped("date:    ", date, 12, out);
  *out << " *\n";
  AppendWrapped("",
                "ironfit's full fit: calibrated_ut = soft_iron * (m_ut - offset_ut), with m_ut[i] "
                "= raw[i] * adjustment[i] * sensitivity (the sensor chain); |calibrated_ut| is "
                "close to radius_ut for every sample. Residual of a sample: |calibrated| - radius, "
                "over the samples the fit used (saturated samples and outliers left out).",
                0, out);
  for (const ImuPart& part : parts) {
    const ImuCalibration& imu = *part.imu;
    *out << " *\n";
    AppendWrapped(
        part.label + ": ",
        Printf("%zu samples read, %zu used, %zu saturated, %zu outliers.", imu.samples.read,
               imu.samples.used, imu.samples.saturated, imu.samples.outliers),
        4, out);
    std::string rms = "residual rms:";
    if (part.fit) rms += " " + Rms("fit", imu.fit_residuals) + ",";
    if (imu.minmax_ok) rms += " " + Rms("min/max", imu.minmax_residuals) + ",";
    if (part.seed) {
      rms += " " + Rms("seed formula", imu.firmware->residuals) + ", " +
             Rms("corrected order", imu.firmware->corrected_residuals) + ",";
    }
    if (rms.back() == ',') {
      rms.back() = '.';
      AppendWrapped("  ", rms, 4, out);
    }
    if (part.seed) {
      const FirmwareJudgement& f = *imu.firmware;
      std::string range = "raw counts as recorded (Magminval .. Magmaxval):";
      for (int i = 0; i < 3; ++i) {
        std::string axis =
            Printf("%c %.0f .. %.0f%s", "xyz"[i], f.raw_min[i], f.raw_max[i], i < 2 ? "," : ".");
        for (char& c : axis) {
          if (c == ' ') c = kGlue;
        }
        range += " " + axis;
      }
      AppendWrapped("  ", range, 4, out);
    }
    if (!part.fit) {
      std::string why = imu.status.ok() ? std::string("its values are not finite in float")
                                        : imu.status.message();
      AppendWrapped("  ",
                    "NO FULL FIT: " + why +
                        ". ironfit_fit_ok is 0 and ironfit_calibrate returns 0 (and writes "
                        "0, 0, 0) for this IMU.",
                    4, out);
    }
    if (!part.seed) {
      const char* why = !imu.minmax_ok              ? "min/max could not be computed"
                        : !imu.firmware.has_value() ? "the seed formula was not evaluated"
                                                    : "its values are not finite in float";
      AppendWrapped("  ",
                    std::string("NO SEED CONSTANTS: ") + why +
                        ". ironfit_seed_ok is 0 and the seed formula gives 0 for this IMU "
                        "(offset 0, scale 1, factor 1, avg 0).",
                    4, out);
    }
  }
  *out << " */\n";
}

// One "{...}, /* IMU k "name" */" line per IMU.
template <typename RowFunction>
void AppendRows(const std::vector<ImuPart>& parts, RowFunction row, std::ostringstream* out) {
  for (std::size_t k = 0; k < parts.size(); ++k) {
    *out << "    " << row(parts[k]) << (k + 1 < parts.size() ? "," : " ") << " /* "
         << parts[k].label << " */\n";
  }
}

void AppendSeedSection(const SensorChain& chain, const std::vector<ImuPart>& parts,
                       std::ostringstream* out) {
  const bool lis2mdl = chain.model() == SensorModel::kLis2mdl;
  // One chain per file, so one sensitivity; the first IMU with constants carries it.
  float sensitivity = static_cast<float>(chain.sensitivity_ut_per_lsb());
  for (const ImuPart& part : parts) {
    if (part.seed) {
      sensitivity = part.imu->firmware->constants.sensitivity;
      break;
    }
  }
  *out << "\n/* ---- The seed firmware formula "
          "-------------------------------------------------------"
          "--\n"
       << " * Today's " << (lis2mdl ? "LIS2MDL" : "MPU9250 (AK8963)")
       << " firmware, per IMU k_imu and axis i, on the raw int16 counts; these\n"
       << " * constants let the seed's own line compile unchanged:\n"
       << " *\n"
       << " *   gimuNew[k_imu].magvalue[i] = (int16)((((float)gimuNew[k_imu].magvalue[i] -\n"
       << " *       offset[k_imu][i]) / scale[k_imu][i]) * sensitivity * factor[k_imu][i] * "
          "avg[k_imu]);\n"
       << " *\n"
       << " *   scale[k][i]  = (Magmaxval[k][i] - Magminval[k][i]) / 2      (raw counts)\n"
       << " *   avg[k]       = (scale[k][0] + scale[k][1] + scale[k][2]) / 3\n";
  if (lis2mdl) {
    *out << " *   offset[k][i] = 0, factor[k][i] = 1                           (LIS2MDL)\n"
         << " *\n"
         << " * offset is 0 because the chip subtracts its offset registers (below) from every\n"
         << " * reading: the counts this formula sees are raw - register, and scale and avg are\n"
         << " * their half-ranges. Write the registers first.\n";
  } else {
    *out << " *   offset[k][i] = (Magmaxval[k][i] + Magminval[k][i]) / 2      (MPU9250)\n"
         << " *   factor[k][i] = (MagCal[k][i] + 128) / 256, MagCal = ASA      (MPU9250)\n";
  }
  *out << " *\n"
       << " * The result is whole uT, truncated toward zero by the cast. The factor multiplies "
          "after\n"
       << " * each axis was normalised by its own range, which re-distorts the sphere by the "
          "spread\n"
       << " * of the three factors. The CORRECTED ORDER (ironfit) takes the factor inside the\n"
       << " * normalisation and needs one other average instead of factor and avg:\n"
       << " *\n"
       << " *   (int16)((((float)raw[i] - offset[k][i]) / scale[k][i]) * sensitivity * "
          "avg_adjusted[k])\n"
       << " *   avg_adjusted[k] = (factor[k][0] * scale[k][0] + factor[k][1] * scale[k][1]\n"
       << " *                      + factor[k][2] * scale[k][2]) / 3\n"
       << " *\n"
       << " * sensitivity is the sensor chain's uT/LSB (the seed's firmware has 0.1495; ironfit\n"
       << " * follows the datasheet's 0.15 unless --sensitivity_ut says otherwise). Short names\n"
       << " * collide easily: #define IRONFIT_NO_SEED_NAMES before the include to leave them out.\n"
       << " */\n";
  *out << "static const int ironfit_seed_ok[IRONFIT_NUM_IMUS] = {";
  for (std::size_t k = 0; k < parts.size(); ++k) *out << (k ? ", " : "") << (parts[k].seed ? 1 : 0);
  *out << "};\n\n#ifndef IRONFIT_NO_SEED_NAMES\n";
  *out << "static const float sensitivity = " << FloatLiteral(sensitivity) << "; /* uT/LSB */\n";
  // Constants that make the formula give 0 where there are none: never a plausible field.
  const FirmwareConstants none = [] {
    FirmwareConstants c;
    c.avg = 0.0f;
    return c;
  }();
  auto constants = [&](const ImuPart& p) -> const FirmwareConstants& {
    return p.seed ? p.imu->firmware->constants : none;
  };
  *out << "static const float offset[IRONFIT_NUM_IMUS][3] = { /* raw counts */\n";
  AppendRows(
      parts, [&](const ImuPart& p) { return Row3(constants(p).offset); }, out);
  *out << "};\nstatic const float scale[IRONFIT_NUM_IMUS][3] = { /* raw counts */\n";
  AppendRows(
      parts, [&](const ImuPart& p) { return Row3(constants(p).scale); }, out);
  *out << "};\nstatic const float factor[IRONFIT_NUM_IMUS][3] = {\n";
  AppendRows(
      parts, [&](const ImuPart& p) { return Row3(constants(p).factor); }, out);
  *out << "};\nstatic const float avg[IRONFIT_NUM_IMUS] = { /* raw counts */\n";
  AppendRows(
      parts, [&](const ImuPart& p) { return FloatLiteral(constants(p).avg); }, out);
  *out << "};\n/* The corrected order (above), not the seed's: use it without factor. */\n"
       << "static const float avg_adjusted[IRONFIT_NUM_IMUS] = { /* raw counts */\n";
  AppendRows(
      parts,
      [&](const ImuPart& p) { return FloatLiteral(p.seed ? p.imu->firmware->avg_adjusted : 0.0); },
      out);
  *out << "};\n#endif /* IRONFIT_NO_SEED_NAMES */\n";
}

void AppendLis2mdlSection(const std::vector<ImuPart>& parts, std::ostringstream* out) {
  *out
      << "\n/* ---- LIS2MDL hard-iron offset registers ------------------------------------------"
         "------\n"
      << " * The chip subtracts these from every reading when they are written "
         "(STMicroelectronics\n"
      << " * LIS2MDL datasheet DS12144, register description, OFFSET_X_REG_L (45h) ..\n"
      << " * OFFSET_Z_REG_H (4Ah); ST's driver lis2mdl_reg.c, lis2mdl_mag_user_offset_set: \"Data\n"
      << " * format is the same of output data raw: two's complement with 1LSb = 1.5mG. These\n"
      << " * values act on the magnetic output data value in order to delete the environmental\n"
      << " * offset\"). So each value is the hard-iron offset in output counts (0.15 uT), with "
         "the\n"
      << " * sign of the offset: the min/max centre (Magmaxval + Magminval) / 2, rounded, that "
         "the\n"
      << " * seed formula's offset 0 relies on. The bytes are in register order, low byte first,\n"
      << " * for one 6-byte write from OFFSET_X_REG_L (0x45). Power-on value: 0.\n"
      << " */\n";
  for (int r = 0; r < 6; ++r) {
    *out << "#define IRONFIT_LIS2MDL_" << kLis2mdlOffsetRegisterNames[r]
         << Printf(" 0x%02X\n", kLis2mdlOffsetRegisterBase + r);
  }
  *out << "static const int16_t ironfit_lis2mdl_offset_register[IRONFIT_NUM_IMUS][3] = {\n";
  AppendRows(
      parts,
      [](const ImuPart& p) {
        const std::array<int16_t, 3> v =
            p.seed ? p.imu->firmware->offset_registers : std::array<int16_t, 3>{0, 0, 0};
        return Printf("{%d, %d, %d}", v[0], v[1], v[2]);
      },
      out);
  *out << "};\n/* X_L, X_H, Y_L, Y_H, Z_L, Z_H */\n"
       << "static const uint8_t ironfit_lis2mdl_offset_register_bytes[IRONFIT_NUM_IMUS][6] = {\n";
  AppendRows(
      parts,
      [](const ImuPart& p) {
        const std::array<int16_t, 3> v =
            p.seed ? p.imu->firmware->offset_registers : std::array<int16_t, 3>{0, 0, 0};
        std::string row = "{";
        for (int i = 0; i < 3; ++i) {
          const uint16_t bits = static_cast<uint16_t>(v[i]);  // Two's complement.
          row += Printf("%s0x%02X, 0x%02X", i ? ", " : "", bits & 0xFFu, bits >> 8);
        }
        return row + "}";
      },
      out);
  *out << "};\n";
}

void AppendFitSection(const SensorChain& chain, const std::vector<ImuPart>& parts,
                      std::ostringstream* out) {
  const bool lis2mdl = chain.model() == SensorModel::kLis2mdl;
  const Eigen::Vector3d ut_per_count = chain.adjustment() * chain.sensitivity_ut_per_lsb();
  *out << "\n/* ---- ironfit's full fit -----------------------------------------------------------"
          "------\n"
       << " * m_ut[i] = raw[i] * ironfit_ut_per_count[i]            (the sensor chain)\n"
       << " * calibrated_ut = ironfit_soft_iron[k] * (m_ut - ironfit_offset_ut[k])\n"
       << " * |calibrated_ut| ~ ironfit_radius_ut[k]. Zeros where ironfit_fit_ok[k] is 0.\n"
       << " */\n";
  *out << "static const float ironfit_sensitivity_ut_per_lsb = "
       << FloatLiteral(chain.sensitivity_ut_per_lsb()) << ";\n";
  if (chain.model() == SensorModel::kAk8963) {
    *out << "/* (ASA + 128) / 256 for ASA " << chain.asa()[0] << ", " << chain.asa()[1] << ", "
         << chain.asa()[2] << " */\n";
  }
  *out << "static const float ironfit_adjustment[3] = " << Row3(chain.adjustment()) << ";\n"
       << "/* adjustment * sensitivity */\n"
       << "static const float ironfit_ut_per_count[3] = " << Row3(ut_per_count) << ";\n";
  *out << "/* A count at or beyond these is saturated (the register clipped): leave it out. */\n"
       << Printf("#define IRONFIT_SATURATION_LOW_COUNTS (%.0f)\n", chain.saturation_low())
       << Printf("#define IRONFIT_SATURATION_HIGH_COUNTS %.0f\n", chain.saturation_high());
  *out << "static const int ironfit_fit_ok[IRONFIT_NUM_IMUS] = {";
  for (std::size_t k = 0; k < parts.size(); ++k) *out << (k ? ", " : "") << (parts[k].fit ? 1 : 0);
  *out << "};\n";
  const Calibration zero = [] {
    Calibration c;
    c.soft_iron.setZero();
    return c;
  }();
  auto fit = [&](const ImuPart& p) -> const Calibration& {
    return p.fit ? p.imu->fit.calibration : zero;
  };
  *out << "static const float ironfit_offset_ut[IRONFIT_NUM_IMUS][3] = {\n";
  AppendRows(
      parts, [&](const ImuPart& p) { return Row3(fit(p).offset_ut); }, out);
  *out << "};\n/* The same offset in raw counts: offset_ut / ut_per_count. */\n"
       << "static const float ironfit_offset_counts[IRONFIT_NUM_IMUS][3] = {\n";
  AppendRows(
      parts, [&](const ImuPart& p) { return Row3(fit(p).offset_ut.cwiseQuotient(ut_per_count)); },
      out);
  *out << "};\n/* Symmetric, row-major. */\n"
       << "static const float ironfit_soft_iron[IRONFIT_NUM_IMUS][3][3] = {\n";
  AppendRows(
      parts,
      [&](const ImuPart& p) {
        const Eigen::Matrix3d& s = fit(p).soft_iron;
        return "{" + Row3(Eigen::Vector3d(s.row(0).transpose())) + ",\n     " +
               Row3(Eigen::Vector3d(s.row(1).transpose())) + ",\n     " +
               Row3(Eigen::Vector3d(s.row(2).transpose())) + "}";
      },
      out);
  *out << "};\nstatic const float ironfit_radius_ut[IRONFIT_NUM_IMUS] = {\n";
  AppendRows(
      parts, [&](const ImuPart& p) { return FloatLiteral(fit(p).radius_ut); }, out);
  *out << "};\n";

  *out
      << "\n/* 1 when any axis of a raw sample is at the register's limit (the seed's formula and\n"
      << " * ironfit_calibrate would use it regardless). The AK8963's HOFL flag (ST2 bit 3) says\n"
      << " * the same and should be checked too. */\n"
      << "static inline int ironfit_saturated(const int16_t raw[3]) {\n"
      << "  for (int i = 0; i < 3; ++i) {\n"
      << "    if (raw[i] <= IRONFIT_SATURATION_LOW_COUNTS || raw[i] >= "
         "IRONFIT_SATURATION_HIGH_COUNTS) {\n"
      << "      return 1;\n"
      << "    }\n"
      << "  }\n"
      << "  return 0;\n"
      << "}\n";
  *out << "\n/* The calibrated field in uT of one raw sample of IMU k (0 .. IRONFIT_NUM_IMUS - 1), "
          "from\n"
       << " * the counts as the register holds them";
  if (lis2mdl) {
    *out
        << " with the offset registers at 0, as when the samples\n"
        << " * were recorded. Define IRONFIT_OFFSET_REGISTERS_WRITTEN before the include when the\n"
        << " * firmware writes ironfit_lis2mdl_offset_register[k] into the chip: the registers "
           "are\n"
        << " * then added back, so the result is the same.\n";
  } else {
    *out << ".\n";
  }
  *out << " * Returns 1; or 0, writing 0, 0, 0, when k is out of range or IMU k has no full fit.\n"
       << " * Float arithmetic only, no libm. */\n";
  if (!lis2mdl) {
    *out << "#ifdef IRONFIT_OFFSET_REGISTERS_WRITTEN\n"
         << "#error \"IRONFIT_OFFSET_REGISTERS_WRITTEN: only the LIS2MDL has offset registers\"\n"
         << "#endif\n";
  }
  *out << "static inline int ironfit_calibrate(int k, const int16_t raw[3], float "
          "calibrated_ut[3]) {\n"
       << "  float d[3];\n"
       << "  if (k < 0 || k >= IRONFIT_NUM_IMUS || !ironfit_fit_ok[k]) {\n"
       << "    calibrated_ut[0] = calibrated_ut[1] = calibrated_ut[2] = 0.0f;\n"
       << "    return 0;\n"
       << "  }\n"
       << "  for (int i = 0; i < 3; ++i) {\n";
  if (lis2mdl) {
    *out << "#ifdef IRONFIT_OFFSET_REGISTERS_WRITTEN\n"
         << "    /* Exact: whole counts below 2^24 add without rounding in float. */\n"
         << "    const float counts = (float)raw[i] + "
            "(float)ironfit_lis2mdl_offset_register[k][i];\n"
         << "#else\n"
         << "    const float counts = (float)raw[i];\n"
         << "#endif\n";
  } else {
    *out << "    const float counts = (float)raw[i];\n";
  }
  *out << "    d[i] = counts * ironfit_ut_per_count[i] - ironfit_offset_ut[k][i];\n"
       << "  }\n"
       << "  for (int i = 0; i < 3; ++i) {\n"
       << "    calibrated_ut[i] = ironfit_soft_iron[k][i][0] * d[0] + ironfit_soft_iron[k][i][1] * "
          "d[1] +\n"
       << "                       ironfit_soft_iron[k][i][2] * d[2];\n"
       << "  }\n"
       << "  return 1;\n"
       << "}\n";
}

}  // namespace

Status CheckFirmwareHeaderSensor(const SensorChain& chain) {
  if (!chain.reads_counts()) {
    return Status::BadInput(
        "--header needs raw int16 counts of a sensor with a firmware formula (--sensor=ak8963 "
        "or --sensor=lis2mdl); a generic sensor's calibration is in --json");
  }
  return Status::Ok();
}

Status FormatFirmwareHeader(const std::string& source, const SensorChain& chain,
                            const std::vector<ImuCalibration>& results, const std::string& date,
                            std::string* header) {
  Status status = CheckFirmwareHeaderSensor(chain);
  if (!status.ok()) return status;
  if (results.empty()) return Status::BadInput("--header: no IMU to write");
  const std::vector<ImuPart> parts = Parts(results);

  std::ostringstream out;
  AppendTopComment(source, chain, parts, date, &out);
  out << "#ifndef IRONFIT_CALIBRATION_H_\n#define IRONFIT_CALIBRATION_H_\n\n"
      << "#include <stdint.h>\n\n"
      << "#define IRONFIT_NUM_IMUS " << parts.size() << "\n"
      << "#define IRONFIT_SENSOR_"
      << (chain.model() == SensorModel::kLis2mdl ? "LIS2MDL" : "AK8963") << " 1\n\n"
      << "/* Index k of every array below is the IMU of this name. */\n"
      << "static const char* const ironfit_imu_names[IRONFIT_NUM_IMUS] = {\n";
  AppendRows(
      parts, [](const ImuPart& p) { return CStringLiteral(p.imu->imu); }, &out);
  out << "};\n";
  AppendSeedSection(chain, parts, &out);
  if (chain.model() == SensorModel::kLis2mdl) AppendLis2mdlSection(parts, &out);
  AppendFitSection(chain, parts, &out);
  out << "\n#endif /* IRONFIT_CALIBRATION_H_ */\n";
  *header = out.str();
  return Status::Ok();
}

std::string FormatUtcDate(std::time_t time) {
  std::tm utc{};
  if (gmtime_r(&time, &utc) == nullptr) return "unknown date";
  char buffer[64];
  if (std::strftime(buffer, sizeof(buffer), "%Y-%m-%d %H:%M:%S UTC", &utc) == 0) {
    return "unknown date";
  }
  return buffer;
}

}  // namespace ironfit
