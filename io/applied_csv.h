// The output of `ironfit apply`: every data row of the input, in order, with all its columns
// as written, and five more: the calibrated field cal_x_ut, cal_y_ut, cal_z_ut, its magnitude
// cal_norm_ut, and cal_flag ("" for a sample the calibration is good for, "saturated" or
// "outlier"). The header gets the five names; comments and blank lines are left out; the
// input's separator is kept, line ends become "\n".
#ifndef IRONFIT_IO_APPLIED_CSV_H_
#define IRONFIT_IO_APPLIED_CSV_H_

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "io/samples_csv.h"

namespace ironfit {

enum class AppliedFlag { kNone, kSaturated, kOutlier };

struct AppliedRow {
  Eigen::Vector3d calibrated_ut = Eigen::Vector3d::Zero();
  AppliedFlag flag = AppliedFlag::kNone;
};

// text is the whole input that table was read from; rows has one entry per table row.
std::string FormatAppliedCsv(std::string_view text, const SampleTable& table,
                             const std::vector<AppliedRow>& rows);

}  // namespace ironfit

#endif  // IRONFIT_IO_APPLIED_CSV_H_
