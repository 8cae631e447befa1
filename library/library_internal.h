// What the public interface's opaque types hold, and the conversions between the public types
// (include/ironfit/ironfit.h) and the layers' own, shared by the library's files.
#ifndef IRONFIT_LIBRARY_LIBRARY_INTERNAL_H_
#define IRONFIT_LIBRARY_LIBRARY_INTERNAL_H_

#include <Eigen/Core>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "common/status.h"
#include "io/samples_csv.h"
#include "ironfit/ironfit.h"
#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"

namespace ironfit {
namespace api {

struct Samples::Impl {
  SampleTable table;
};

struct Result::Impl {
  CalibrationRun run;  // Whole, samples included: Write draws the plots from run.imus.
  std::vector<ImuResult> imus;
  api::Status outcome;
};

// Runs a public function's body. The layers report what a user's input can make fail as a
// Status; what is left (an allocation that fails on a huge input, a library's exception) must
// not cross the interface either, so it becomes kUnavailable with what it said.
template <typename Body>
api::Status Guarded(Body body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return {Code::kUnavailable, "out of memory"};
  } catch (const std::exception& error) {
    return {Code::kUnavailable, std::string("internal error: ") + error.what()};
  } catch (...) {
    return {Code::kUnavailable, "internal error"};
  }
}

// The layers' Status as the public one: the same message, the code as `ironfit` exits.
api::Status PublicStatus(const ironfit::Status& status);

// Options checked as `ironfit fit` checks its flags: every parameter and gate by name, then
// the whole (MakeFitSettings).
ironfit::Status SettingsFor(const Options& options, FitSettings* settings);

Vector3 PublicVector(const Eigen::Vector3d& vector);
Matrix3 PublicMatrix(const Eigen::Matrix3d& matrix);

// One IMU's public result, from its calibration and the samples it was fitted to.
ImuResult PublicImuResult(const ImuCalibration& calibration, const ImuSamples& samples);

}  // namespace api
}  // namespace ironfit

#endif  // IRONFIT_LIBRARY_LIBRARY_INTERNAL_H_
