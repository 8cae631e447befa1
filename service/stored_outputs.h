// The formats GET /v1/calibrations/ID answers (docs/service.md, "Formats"), and the outputs of
// `ironfit fit` that the service does not store but makes again on request: the HTML report
// (`fit --report`) and the ArduPilot and PX4 parameter files (`fit --ardupilot`, `--px4`).
//
// Why made again rather than stored: the service already keeps what a calibration was computed
// from (the samples as received, compressed, and the query and gates: calibration_store.h),
// so any output can be made from it. A report is larger than the samples it plots (a few
// hundred kB of SVG per IMU against ~20 kB compressed for a handheld turn), and most are never
// read. A fit of the stored samples costs what the POST cost (milliseconds for a handheld
// turn, in a fit slot), and the service fits on one thread, so the same ironfit computes the
// same calibration bit for bit. The calibration made again is compared with the stored one
// before anything is answered: a page or a parameter file that describes other numbers than
// the stored calibration (another ironfit version fitting differently) is refused, never sent.
#ifndef IRONFIT_SERVICE_STORED_OUTPUTS_H_
#define IRONFIT_SERVICE_STORED_OUTPUTS_H_

#include <cstdint>
#include <string>

#include "common/status.h"
#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"
#include "service/calibration_store.h"

namespace ironfit {

struct StoredFormat {
  const char* name;          // ?format=NAME
  const char* content_type;  // The answer's Content-Type.
  const char* extension;     // Of the Content-Disposition filename; "" for JSON (none).
  bool attachment;           // Content-Disposition attachment (a file to save) or inline.
  bool made_again;           // Computed from the stored samples (see above).
  bool needs_samples;        // Read with the samples from the store.
};

// The format of that name; nullptr when there is none.
const StoredFormat* FindStoredFormat(const std::string& name);
// "json, header, csv, html, parm or params", for the message of an unknown format.
std::string StoredFormatNames();

// The Content-Disposition of calibration `id` in `format`: `attachment; filename="..."`.
std::string ContentDisposition(int64_t id, const StoredFormat& format);

// The settings `stored` was calibrated with: its stored query (every fit parameter, the
// device left out) and the gates the server had then. Unavailable when the stored record
// cannot be read back (a corrupt row, a query this ironfit no longer accepts).
Status StoredFitSettings(const StoredCalibration& stored, FitSettings* settings);

// An output made again (`format` with made_again) from `run`, the stored samples calibrated
// with StoredFitSettings. *http_status is 200 with *text, or the status of the refusal in the
// Status: 422 for a calibration the autopilot would reject (the autopilot file's message),
// 409 when the calibration made again differs from the stored one. `compass_index` as
// AutopilotParamsOptions::compass_index.
Status MakeStoredOutput(const StoredCalibration& stored, const StoredFormat& format,
                        const CalibrationRun& run, int compass_index, int* http_status,
                        std::string* text);

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_STORED_OUTPUTS_H_
