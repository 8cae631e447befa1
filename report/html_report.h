// The report of `ironfit fit` as one self-contained HTML5 page: the numbers of the text report
// (io/text_report.cc, formatted alike) in tables, the warnings, and the plots of svg_plots.h
// inline. No external CSS, scripts or fonts, so it opens offline; it is also well-formed XML
// (XHTML syntax), so that tests can check it with an XML parser.
#ifndef IRONFIT_REPORT_HTML_REPORT_H_
#define IRONFIT_REPORT_HTML_REPORT_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "io/calibration_json.h"
#include "sensors/sensor_chain.h"
#include "solver/imu_calibration.h"

namespace ironfit {

// source: the samples file as the text report names it. samples_ut[k] are the samples that
// results[k] was calibrated from (the vector given to CalibrateImu), or null to leave out its
// plots; a shorter vector leaves out the rest. generated_at is printed as given, e.g.
// "2026-12-14 20:45 UTC" (empty: not shown), so that the output is reproducible. input: how
// the samples were read, shown below the header (report_model.h).
std::string FormatHtmlReport(const std::string& source, const SensorChain& chain,
                             const std::vector<ImuCalibration>& results,
                             const std::vector<const std::vector<Eigen::Vector3d>*>& samples_ut,
                             const std::string& generated_at, const CalibrationInput& input = {});

}  // namespace ironfit

#endif  // IRONFIT_REPORT_HTML_REPORT_H_
