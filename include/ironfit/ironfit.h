// ironfit's public C++ interface: read magnetometer samples in any format `ironfit fit` reads,
// calibrate them (the classic min/max method beside the full ellipsoid fit, with standard
// errors, coverage, warnings and the quality gates' verdict), apply a calibration to samples,
// and write every output `ironfit fit` writes. The numbers are the command line's: the same
// code makes them (docs/library.md).
//
// Every failure is a Status, with the command line's message; nothing here throws or aborts
// across this interface. Everything else in ironfit is internal and may change.
//
//   ironfit::api::Samples samples;
//   ironfit::api::Status status = ironfit::api::ReadSamples("samples.csv", {}, &samples);
//   ironfit::api::Options options;
//   options.Set("sensor", "ak8963").Set("asa", "176,178,165");
//   ironfit::api::Result result;
//   if (status.ok()) status = ironfit::api::Calibrate(samples, options, &result);
#ifndef IRONFIT_IRONFIT_H_
#define IRONFIT_IRONFIT_H_

#include <array>
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ironfit {
namespace api {

// "0.6.0": the library's version, which is the command line's (`ironfit --version`).
std::string Version();

using Vector3 = std::array<double, 3>;
using Matrix3 = std::array<Vector3, 3>;  // Row-major: matrix[row][column].

// How a call ended, numbered as `ironfit` exits (docs/cli.md, "Exit status").
enum class Code {
  kOk = 0,
  kUnavailable = 1,   // A resource ironfit needs is missing (the field model), or the store.
  kBadInput = 2,      // A malformed file or option.
  kUndetermined = 3,  // The samples cannot determine the calibration asked for.
  kGateFailed = 4,    // Calibrated, but a quality gate fails (Result::verdict is "fail").
};

class Status {
 public:
  Status() = default;
  Status(Code code, std::string message) : code_(code), message_(std::move(message)) {}
  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  // What `ironfit` would print after "ironfit: ", naming the file and line where there is one.
  const std::string& message() const { return message_; }
  // The exit status `ironfit fit` would end with: static_cast<int>(code()).
  int exit_status() const { return static_cast<int>(code_); }

 private:
  Code code_ = Code::kOk;
  std::string message_;
};

// The settings of `ironfit fit`, by the names of its flags and with their values as text, as
// on the command line and in the service's query (docs/cli.md): "sensor", "asa",
// "input_scale", "columns", "imu_column", "format", "accel_columns", "model", "loss",
// "field_ut", "location", "date", "align", "spacing_ut", ... . A name not set keeps the
// command line's default. Gates are set the same way by their flag names ("max_rms_percent",
// "min_coverage", ...; 0 turns a gate off). An unknown name or a malformed value is kBadInput
// from the call that uses the options, with the message `ironfit fit` gives for that flag.
struct Options {
  std::map<std::string, std::string> parameters;
  std::map<std::string, double> gates;

  Options& Set(const std::string& name, const std::string& value) {
    parameters[name] = value;
    return *this;
  }
  Options& SetGate(const std::string& name, double limit) {
    gates[name] = limit;
    return *this;
  }
};

// A samples table: the field values as written (counts, or the unit the chain turns into
// µT), with each row's IMU and accelerometer values when the input has them.
class Samples {
 public:
  Samples();
  ~Samples();
  Samples(const Samples& other);
  Samples& operator=(const Samples& other);
  Samples(Samples&& other) noexcept;
  Samples& operator=(Samples&& other) noexcept;

  std::size_t size() const;
  std::vector<Vector3> values() const;    // As written, one per row.
  std::vector<std::string> imus() const;  // Each row's IMU name ("0" without an IMU column).
  std::vector<Vector3> accel() const;     // Empty without accelerometer values.
  const std::string& source() const;      // The file's name, or the name given to FromValues.
  const std::string& format() const;      // "csv", "motioncal", "ulog", or "values".

  struct Impl;  // Internal.
  const Impl& impl() const { return *impl_; }
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Reads a samples file ("-": standard input) in any format `ironfit fit` reads, as its
// options say (columns, imu_column, format, accel_columns, sensor, ...); the file is never
// written.
Status ReadSamples(const std::string& path, const Options& options, Samples* samples);
// The same, from the file's bytes in memory; source_name names it in messages.
Status ParseSamples(const std::string& bytes, const std::string& source_name,
                    const Options& options, Samples* samples);
// Samples from values already in memory, one IMU; accel is empty or one per value. Values
// must be finite (kBadInput naming the first that is not); Calibrate holds them to the rule a
// file's rows meet for its sensor options (whole counts in range for a counts sensor).
Status SamplesFromValues(const std::vector<Vector3>& values, const std::vector<Vector3>& accel,
                         const std::string& source_name, Samples* samples);

// The classic min/max method: per axis, offset = (max + min) / 2, scale = (max − min) / 2, and
// calibrated = (m − offset) / scale · average, average being the mean of the three scales.
struct MinMax {
  bool ok = false;
  Vector3 offset_ut{};
  Vector3 scale_ut{};
  double average_ut = 0.0;
  Vector3 min_ut{};
  Vector3 max_ut{};
  double rms_ut = 0.0;  // Residual rms of |calibrated| − average over the unsaturated samples.
};

// One quality gate's judgement (docs/cli.md, "Quality gates").
struct Gate {
  std::string name;  // The flag's: "max_rms_percent", ...
  double value = 0.0;
  double limit = 0.0;
  bool passed = true;
};

// One IMU's calibration: calibrated = soft_iron · (measured_ut − offset_ut), on a sphere of
// radius_ut; with an alignment, correction = rotation · soft_iron takes it into the
// accelerometer's axes.
struct ImuResult {
  std::string imu;
  Status status;  // Why this IMU could not be calibrated (kUndetermined), when it could not.
  std::size_t samples_read = 0;
  std::size_t samples_saturated = 0;
  // Kept by the fit: neither saturated, left out for --spacing_ut, nor an outlier.
  std::size_t samples_used = 0;
  std::size_t outliers = 0;  // Rejected by the robust fit.
  MinMax minmax;

  bool fit_ok = false;
  std::string model;  // "full", "diagonal", "sphere".
  Vector3 offset_ut{};
  Matrix3 soft_iron{};
  double radius_ut = 0.0;
  Vector3 offset_stddev_ut{};  // 1σ standard errors from the fit's covariance.
  Matrix3 soft_iron_stddev{};  // Per entry; 0 where the model fixes it.
  double radius_stddev_ut = 0.0;
  double rms_ut = 0.0;  // Residual rms over the samples the fit kept.
  double rms_percent = 0.0;
  // Share of the 100 equal-area cells of directions the samples hit (the calibration file's
  // "coverage"; without a fit, of the min/max-calibrated samples).
  double coverage = 0.0;
  // |soft_iron · (m − offset_ut)| − radius_ut, µT, for each sample the fit was given
  // (samples_used + outliers of them), in the samples' order; outliers flagged in `outlier`.
  std::vector<double> residuals_ut;
  std::vector<bool> outlier;

  bool aligned = false;
  Matrix3 rotation{};    // Magnetometer (calibrated) -> accelerometer axes, when aligned.
  Matrix3 correction{};  // rotation · soft_iron when aligned, else soft_iron.
  double dip_deg = 0.0;  // When aligned.

  std::string verdict;      // "pass", "fail", or "" without a fit.
  std::vector<Gate> gates;  // Every gate that is on, passed or not.
  std::vector<std::string> warnings;
};

// Every output `ironfit fit` can write; empty paths are not written. All are written whole
// or none is (an existing file is replaced only once every output is ready).
struct OutputFiles {
  std::string json;       // The calibration file (docs/calibration-format.md).
  std::string header;     // The C header for firmware.
  std::string report;     // The HTML report.
  std::string plots_dir;  // The SVG plots.
  std::string ardupilot;  // ArduPilot's .parm parameters.
  std::string px4;        // PX4's .params parameters.
};

class Result {
 public:
  Result();
  ~Result();
  Result(const Result& other);
  Result& operator=(const Result& other);
  Result(Result&& other) noexcept;
  Result& operator=(Result&& other) noexcept;

  const std::vector<ImuResult>& imus() const;
  // "pass" when every IMU was calibrated and passes its gates, else "fail".
  std::string verdict() const;
  // The worst IMU's: ok, kUndetermined or kGateFailed, as `ironfit fit` would exit.
  const Status& outcome() const;
  // The report `ironfit fit` prints.
  std::string ToText() const;
  // The calibration file `ironfit fit --json` writes (docs/calibration-format.md).
  std::string ToJson() const;
  // Writes the outputs `files` names; not ok for an output this calibration cannot have
  // (autopilot parameters without a fit, kUndetermined), or for a Result Calibrate did not make.
  Status Write(const OutputFiles& files) const;

  struct Impl;  // Internal.
  const Impl& impl() const { return *impl_; }
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Calibrates every IMU of `samples` as `ironfit fit` does with these options. The Status is
// not ok only when the options or the samples are refused (kBadInput, kUnavailable); a
// calibration the samples cannot determine, or that fails a gate, is in result->outcome().
Status Calibrate(const Samples& samples, const Options& options, Result* result);

// `calibration` applied to each row of `samples` (read with the same sensor options): the
// calibrated field in µT (in the accelerometer's axes where aligned). Rows that are saturated,
// or of an IMU the calibration does not have or could not fit, are NaN.
Status Apply(const Result& calibration, const Samples& samples,
             std::vector<Vector3>* calibrated_ut);

}  // namespace api
}  // namespace ironfit

#endif  // IRONFIT_IRONFIT_H_
