// Telling the lines of a live stream apart one at a time (`ironfit live`), with the readers
// `ironfit fit` uses for a file, so that a recording of the stream read by `fit` gives the same
// samples: a MotionCal `Raw:` line (io/motioncal.h), or a CSV row under the header line the
// stream began with, or without one (io/samples_csv.h).
//
// With SamplesFormat::kAuto the first line that is a sample decides the format: `Raw:` makes the
// stream MotionCal's, a CSV header that names three field columns (or a row of numbers without
// one) makes it CSV. Lines before that and lines of text between samples (a board's banner, a
// "# battery 3.9 V") are other lines; a sample line its reader refuses (a cut line, a field out
// of range, binary noise) is a bad line with the reader's reason. Neither stops the stream.
#ifndef IRONFIT_IO_LIVE_LINES_H_
#define IRONFIT_IO_LIVE_LINES_H_

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>

#include "io/samples_csv.h"

namespace ironfit {

enum class LiveLineKind { kSample, kHeader, kOther, kBad };

struct LiveLine {
  LiveLineKind kind = LiveLineKind::kOther;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();  // The field as written (kSample).
  bool has_imu = false;                             // MotionCal: accel in g, gyro in °/s.
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  std::string problem;  // kBad: what the reader said of it.
};

class LiveLineReader {
 public:
  // options.format: kAuto, kMotionCal or kCsv (a ULog is a file, not a line stream: refused by
  // the caller). The columns options apply as for `fit`.
  explicit LiveLineReader(const SamplesCsvOptions& options) : options_(options) {}

  LiveLine Read(std::string_view line);

  // kAuto until the first sample or CSV header decides it.
  SamplesFormat format() const { return format_; }
  // What a table of these samples says of itself, as the file reader would set it: format
  // ("motioncal", "csv"), declared µT per value, field column names, separator.
  void DescribeTable(SampleTable* table) const;

 private:
  LiveLine ReadMotionCal(std::string_view line);
  LiveLine ReadCsv(std::string_view line);

  SamplesCsvOptions options_;
  SamplesFormat format_ = SamplesFormat::kAuto;
  std::string csv_header_;  // The header line, "" for a stream of rows without one.
  SampleTable described_;   // Format, unit and columns of the first sample read.
};

}  // namespace ironfit

#endif  // IRONFIT_IO_LIVE_LINES_H_
