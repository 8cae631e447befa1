#include "report/firmware_header.h"

#include <fmt/format.h>

#include <cstdint>
#include <functional>
#include <map>

#include "report/c_text.h"
#include "report/firmware_header_template.h"

namespace ironfit {
namespace {

// What the header can say about one IMU: the checks are made once, so that every section
// agrees on which IMUs have which part.
struct ImuPart {
  const ImuCalibration* imu = nullptr;
  bool fit = false;     // The full fit, all of it finite in float.
  bool legacy = false;  // The legacy formula's constants, finite and with no zero scale.
  std::string label;    // "IMU 0 "name"", safe in a comment.
};

bool LegacyUsable(const FirmwareJudgement& firmware) {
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
    part.legacy = imu.minmax_ok && imu.firmware.has_value() && LegacyUsable(*imu.firmware);
    part.label = "IMU " + std::to_string(k) + " \"" + CommentText(imu.imu) + "\"";
    parts.push_back(part);
  }
  return parts;
}

// Spaces glued, so that a wrapped comment never breaks "fit 2.050 uT (4.16 %)".
std::string Glued(std::string text) {
  for (char& c : text) {
    if (c == ' ') c = kCommentGlue;
  }
  return text;
}

std::string Rms(const std::string& label, const ResidualStats& stats) {
  return Glued(label + fmt::format(" {:.3f} uT ({:.2f} %)", stats.rms_ut, stats.rms_percent));
}

// The comment's lines about one IMU: counts, residuals, and what is missing.
std::string ImuSummary(const ImuPart& part) {
  const ImuCalibration& imu = *part.imu;
  std::string out =
      " *\n" + WrappedComment(part.label + ": ",
                              fmt::format("{} samples read, {} used, {} saturated, "
                                          "{} outliers.",
                                          imu.samples.read, imu.samples.used, imu.samples.saturated,
                                          imu.samples.outliers),
                              4);
  std::string rms;
  if (part.fit) rms += " " + Rms("fit", imu.fit_residuals) + ",";
  if (imu.minmax_ok) rms += " " + Rms("min/max", imu.minmax_residuals) + ",";
  if (part.legacy) {
    rms += " " + Rms("legacy formula", imu.firmware->residuals) + ", " +
           Rms("corrected order", imu.firmware->corrected_residuals) + ",";
  }
  if (!rms.empty())
    out += WrappedComment("  ", "residual rms:" + rms.erase(rms.size() - 1) + ".", 4);
  if (part.legacy) {
    const FirmwareJudgement& f = *imu.firmware;
    std::string range = "raw counts as recorded (Magminval .. Magmaxval):";
    for (int i = 0; i < 3; ++i) {
      range += " " + Glued(fmt::format("{} {:.0f} .. {:.0f}{}", "xyz"[i], f.raw_min[i],
                                       f.raw_max[i], i < 2 ? "," : "."));
    }
    out += WrappedComment("  ", range, 4);
  }
  if (!part.fit) {
    const std::string why =
        imu.status.ok() ? "its values are not finite in float" : imu.status.message();
    out += WrappedComment("  ",
                          "NO FULL FIT: " + why +
                              ". ironfit_fit_ok is 0 and ironfit_calibrate returns 0 (and writes "
                              "0, 0, 0) for this IMU.",
                          4);
  }
  if (!part.legacy) {
    const char* why = !imu.minmax_ok              ? "min/max could not be computed"
                      : !imu.firmware.has_value() ? "the legacy formula was not evaluated"
                                                  : "its values are not finite in float";
    out += WrappedComment("  ",
                          std::string("NO LEGACY FORMULA CONSTANTS: ") + why +
                              ". ironfit_legacy_ok is 0 and the legacy formula gives 0 for this "
                              "IMU (offset 0, scale 1, factor 1, avg 0).",
                          4);
  }
  return out;
}

std::string Summary(const std::string& source, const SensorChain& chain,
                    const std::vector<ImuPart>& parts, const std::string& date) {
  std::string out = WrappedComment("source:  ", source, 12) +
                    WrappedComment("sensor:  ", chain.Describe(), 12) +
                    " * IMUs:    " + std::to_string(parts.size()) + "\n" +
                    WrappedComment("date:    ", date, 12) + " *\n";
  out += WrappedComment(
      "",
      "ironfit's full fit: calibrated_ut = soft_iron * (m_ut - offset_ut), with m_ut[i] = raw[i] "
      "* adjustment[i] * sensitivity (the sensor chain); |calibrated_ut| is close to radius_ut "
      "for every sample. Residual of a sample: |calibrated| - radius, over the samples the fit "
      "used (saturated samples and outliers left out).",
      0);
  for (const ImuPart& part : parts) out += ImuSummary(part);
  return out;
}

// One "    {...}, /* IMU k "name" */" line per IMU.
std::string Rows(const std::vector<ImuPart>& parts,
                 const std::function<std::string(const ImuPart&)>& row) {
  std::string out;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    out += "    " + row(parts[k]) + (k + 1 < parts.size() ? "," : " ") + " /* " + parts[k].label +
           " */\n";
  }
  return out;
}

// "1, 0, 1": one flag per IMU.
std::string Flags(const std::vector<ImuPart>& parts, bool ImuPart::*flag) {
  std::string out;
  for (std::size_t k = 0; k < parts.size(); ++k)
    out += (k ? ", " : "") + std::to_string(parts[k].*flag);
  return out;
}

std::string Row3(const std::array<float, 3>& v) {
  return FloatRow(Eigen::Vector3d(v[0], v[1], v[2]));
}

// The legacy formula's constants; where an IMU has none, constants that make the formula give
// 0: never a plausible field.
void AddLegacyValues(const SensorChain& chain, const std::vector<ImuPart>& parts,
                     std::map<std::string, std::string>* values) {
  // One chain per file, so one sensitivity; the first IMU with constants carries it.
  float sensitivity = static_cast<float>(chain.sensitivity_ut_per_lsb());
  for (const ImuPart& part : parts) {
    if (part.legacy) {
      sensitivity = part.imu->firmware->constants.sensitivity;
      break;
    }
  }
  static const FirmwareConstants kNone = [] {
    FirmwareConstants c;
    c.avg = 0.0f;
    return c;
  }();
  const auto constants = [](const ImuPart& p) -> const FirmwareConstants& {
    return p.legacy ? p.imu->firmware->constants : kNone;
  };
  (*values)["legacy_ok"] = Flags(parts, &ImuPart::legacy);
  (*values)["sensitivity"] = FloatLiteral(sensitivity);
  (*values)["offset"] = Rows(parts, [&](const ImuPart& p) { return Row3(constants(p).offset); });
  (*values)["scale"] = Rows(parts, [&](const ImuPart& p) { return Row3(constants(p).scale); });
  (*values)["factor"] = Rows(parts, [&](const ImuPart& p) { return Row3(constants(p).factor); });
  (*values)["avg"] = Rows(parts, [&](const ImuPart& p) { return FloatLiteral(constants(p).avg); });
  (*values)["avg_adjusted"] = Rows(parts, [](const ImuPart& p) {
    return FloatLiteral(p.legacy ? p.imu->firmware->avg_adjusted : 0.0);
  });
}

std::string Lis2mdlRegisters(const std::vector<ImuPart>& parts) {
  const auto registers = [](const ImuPart& p) {
    return p.legacy ? p.imu->firmware->offset_registers : std::array<int16_t, 3>{0, 0, 0};
  };
  return FillTemplate(kLis2mdlRegistersTemplate,
                      {{"registers", Rows(parts,
                                          [&](const ImuPart& p) {
                                            const std::array<int16_t, 3> v = registers(p);
                                            return fmt::format("{{{}, {}, {}}}", v[0], v[1], v[2]);
                                          })},
                       {"register_bytes", Rows(parts, [&](const ImuPart& p) {
                          std::string row;
                          for (const int16_t value : registers(p)) {
                            const uint16_t bits =
                                static_cast<uint16_t>(value);  // Two's complement.
                            row += fmt::format("{}0x{:02X}, 0x{:02X}", row.empty() ? "" : ", ",
                                               bits & 0xFFu, bits >> 8);
                          }
                          return "{" + row + "}";
                        })}});
}

void AddFitValues(const SensorChain& chain, const std::vector<ImuPart>& parts,
                  std::map<std::string, std::string>* values) {
  const Eigen::Vector3d ut_per_count = chain.adjustment() * chain.sensitivity_ut_per_lsb();
  (*values)["chain_sensitivity"] = FloatLiteral(chain.sensitivity_ut_per_lsb());
  (*values)["asa_comment"] = chain.model() == SensorModel::kAk8963
                                 ? fmt::format("/* (ASA + 128) / 256 for ASA {}, {}, {} */\n",
                                               chain.asa()[0], chain.asa()[1], chain.asa()[2])
                                 : "";
  (*values)["adjustment"] = FloatRow(chain.adjustment());
  (*values)["ut_per_count"] = FloatRow(ut_per_count);
  (*values)["saturation_low"] = fmt::format("{:.0f}", chain.saturation_low());
  (*values)["saturation_high"] = fmt::format("{:.0f}", chain.saturation_high());
  (*values)["fit_ok"] = Flags(parts, &ImuPart::fit);
  static const Calibration kZero = [] {
    Calibration c;
    c.soft_iron.setZero();
    return c;
  }();
  const auto fit = [](const ImuPart& p) -> const Calibration& {
    return p.fit ? p.imu->fit.calibration : kZero;
  };
  (*values)["offset_ut"] =
      Rows(parts, [&](const ImuPart& p) { return FloatRow(fit(p).offset_ut); });
  (*values)["offset_counts"] = Rows(parts, [&](const ImuPart& p) {
    return FloatRow(fit(p).offset_ut.cwiseQuotient(ut_per_count));
  });
  (*values)["soft_iron"] = Rows(parts, [&](const ImuPart& p) {
    const Eigen::Matrix3d& s = fit(p).soft_iron;
    return "{" + FloatRow(Eigen::Vector3d(s.row(0).transpose())) + ",\n     " +
           FloatRow(Eigen::Vector3d(s.row(1).transpose())) + ",\n     " +
           FloatRow(Eigen::Vector3d(s.row(2).transpose())) + "}";
  });
  (*values)["radius_ut"] =
      Rows(parts, [&](const ImuPart& p) { return FloatLiteral(fit(p).radius_ut); });
}

}  // namespace

Status CheckFirmwareHeaderSensor(const SensorChain& chain) {
  if (!chain.reads_counts()) {
    return Status::BadInput(
        "--header needs raw int16 counts of a sensor with a firmware formula (--sensor=ak8963 "
        "or --sensor=lis2mdl); a generic sensor's calibration is in --json");
  }
  if (chain.model() != SensorModel::kAk8963 && chain.model() != SensorModel::kLis2mdl) {
    return Status::BadInput(
        "--header is written for --sensor=ak8963 or --sensor=lis2mdl only, "
        "not yet for the " +
        SensorModelName(chain.model()) + "; its calibration is in --json");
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
  const bool lis2mdl = chain.model() == SensorModel::kLis2mdl;
  const SensorPieces& pieces = lis2mdl ? kLis2mdlPieces : kAk8963Pieces;
  std::map<std::string, std::string> values = {
      {"version", IRONFIT_VERSION},
      {"summary", Summary(source, chain, parts, date)},
      {"num_imus", std::to_string(parts.size())},
      {"sensor_macro", lis2mdl ? "LIS2MDL" : "AK8963"},
      {"imu_names", Rows(parts, [](const ImuPart& p) { return CStringLiteral(p.imu->imu); })},
      {"sensor_name", pieces.sensor_name},
      {"legacy_constants_comment", pieces.legacy_constants_comment},
      {"lis2mdl_registers", lis2mdl ? Lis2mdlRegisters(parts) : ""},
      {"calibrate_input_comment", pieces.calibrate_input_comment},
      {"calibrate_guard", pieces.calibrate_guard},
      {"calibrate_counts", pieces.calibrate_counts}};
  AddLegacyValues(chain, parts, &values);
  AddFitValues(chain, parts, &values);
  *header = FillTemplate(kHeaderTemplate, values);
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
