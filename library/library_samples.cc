// The public interface's samples (include/ironfit/ironfit.h): read as `ironfit fit` reads a
// file, or made from values in memory; and the options, checked as its flags are.
#include <cmath>
#include <sstream>

#include "common/outcome.h"
#include "io/samples_reader.h"
#include "library/library_internal.h"

namespace ironfit {
namespace api {

std::string Version() { return IRONFIT_VERSION; }

api::Status PublicStatus(const ironfit::Status& status) {
  if (status.ok()) return {};
  return {static_cast<Code>(ExitStatus(OutcomeOf(status))), status.message()};
}

ironfit::Status SettingsFor(const Options& options, FitSettings* settings) {
  FitParameters parameters;
  for (const auto& [name, value] : options.parameters) {
    const ironfit::Status status = SetFitParameter(name, value, &parameters);
    if (!status.ok()) return status;
  }
  QualityGates gates;
  for (const auto& [name, limit] : options.gates) {
    const ironfit::Status status = SetQualityGate(name, limit, &gates);
    if (!status.ok()) return status;
  }
  return MakeFitSettings(parameters, gates, settings);
}

Vector3 PublicVector(const Eigen::Vector3d& vector) { return {vector[0], vector[1], vector[2]}; }

Matrix3 PublicMatrix(const Eigen::Matrix3d& matrix) {
  Matrix3 result;
  for (int row = 0; row < 3; ++row) result[row] = PublicVector(matrix.row(row).transpose());
  return result;
}

Samples::Samples() : impl_(std::make_unique<Impl>()) {}
Samples::~Samples() = default;
Samples::Samples(const Samples& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
Samples& Samples::operator=(const Samples& other) {
  if (this != &other) *impl_ = *other.impl_;
  return *this;
}
// A moved-from Samples stays usable (empty), as the standard library's containers do.
Samples::Samples(Samples&& other) noexcept : impl_(std::make_unique<Impl>()) {
  impl_.swap(other.impl_);
}
Samples& Samples::operator=(Samples&& other) noexcept {
  impl_.swap(other.impl_);
  return *this;
}

std::size_t Samples::size() const { return impl_->table.values.size(); }

std::vector<Vector3> Samples::values() const {
  std::vector<Vector3> values;
  values.reserve(impl_->table.values.size());
  for (const Eigen::Vector3d& value : impl_->table.values) values.push_back(PublicVector(value));
  return values;
}

std::vector<std::string> Samples::imus() const {
  const SampleTable& table = impl_->table;
  std::vector<std::string> names(table.values.size(), "0");
  for (std::size_t row = 0; row < table.imu.size() && row < names.size(); ++row) {
    names[row] = table.imu_names[table.imu[row]];
  }
  return names;
}

std::vector<Vector3> Samples::accel() const {
  std::vector<Vector3> accel;
  accel.reserve(impl_->table.accel.size());
  for (const Eigen::Vector3d& value : impl_->table.accel) accel.push_back(PublicVector(value));
  return accel;
}

const std::string& Samples::source() const { return impl_->table.source; }
const std::string& Samples::format() const { return impl_->table.format; }

namespace {

// The options' reading part (columns, format, the sensor's counts rule) as `ironfit fit` reads.
ironfit::Status ReadOptionsOf(const Options& options, SamplesCsvOptions* csv) {
  FitSettings settings;
  const ironfit::Status status = SettingsFor(options, &settings);
  if (status.ok()) *csv = settings.csv;
  return status;
}

}  // namespace

api::Status ReadSamples(const std::string& path, const Options& options, Samples* samples) {
  return Guarded([&]() -> api::Status {
    SamplesCsvOptions csv;
    ironfit::Status status = ReadOptionsOf(options, &csv);
    SampleTable table;
    if (status.ok()) status = ReadSamplesFile(path, csv, &table);
    if (status.ok()) samples->impl().table = std::move(table);
    return PublicStatus(status);
  });
}

api::Status ParseSamples(const std::string& bytes, const std::string& source_name,
                         const Options& options, Samples* samples) {
  return Guarded([&]() -> api::Status {
    SamplesCsvOptions csv;
    ironfit::Status status = ReadOptionsOf(options, &csv);
    SampleTable table;
    if (status.ok()) status = ReadSamplesBytes(bytes, source_name, csv, &table);
    if (status.ok()) samples->impl().table = std::move(table);
    return PublicStatus(status);
  });
}

api::Status SamplesFromValues(const std::vector<Vector3>& values, const std::vector<Vector3>& accel,
                              const std::string& source_name, Samples* samples) {
  return Guarded([&]() -> api::Status {
    if (!accel.empty() && accel.size() != values.size()) {
      return {Code::kBadInput, source_name + ": " + std::to_string(accel.size()) +
                                   " accelerometer values for " + std::to_string(values.size()) +
                                   " field values (give one per field value, or none)"};
    }
    const auto check = [&](const std::vector<Vector3>& rows, const char* what, std::string* error) {
      for (std::size_t row = 0; row < rows.size(); ++row) {
        for (int axis = 0; axis < 3; ++axis) {
          if (std::isfinite(rows[row][axis])) continue;
          std::ostringstream message;
          message << source_name << ": " << what << " " << row << " (from 0) has "
                  << rows[row][axis] << " in "
                  << "xyz"[axis] << ": values must be finite";
          *error = message.str();
          return false;
        }
      }
      return true;
    };
    std::string error;
    if (!check(values, "value", &error) || !check(accel, "accelerometer value", &error)) {
      return {Code::kBadInput, error};
    }
    SampleTable table;
    table.format = "values";
    table.source = source_name;
    table.columns = {"x", "y", "z"};
    table.first_line = 1;
    for (const Vector3& value : values) table.values.emplace_back(value[0], value[1], value[2]);
    for (const Vector3& value : accel) table.accel.emplace_back(value[0], value[1], value[2]);
    samples->impl().table = std::move(table);
    return {};
  });
}

}  // namespace api
}  // namespace ironfit
