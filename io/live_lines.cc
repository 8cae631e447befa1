#include "io/live_lines.h"

#include <cctype>

#include "io/motioncal.h"

namespace ironfit {

namespace {

// Whether a line is a row of numbers rather than text: its first character that is not a blank
// starts a number. Text lines between samples are other lines, not bad ones.
bool StartsWithNumber(std::string_view line) {
  for (const char c : line) {
    if (c == ' ' || c == '\t') continue;
    return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
  }
  return false;
}

// The reader's message without the "line:1: " it gives a one-line text.
std::string Reason(const Status& status) {
  const std::string& message = status.message();
  const std::size_t at = message.find(": ");
  const std::size_t second = at == std::string::npos ? at : message.find(": ", at + 2);
  return second == std::string::npos ? message : message.substr(second + 2);
}

// A row of zeros with as many fields as the header line: the fields are what its first
// separator of ',', ';', tab (else runs of spaces) splits it into.
std::string ZerosRowFor(std::string_view header) {
  char separator = ' ';
  for (const char c : {',', ';', '\t'}) {
    if (header.find(c) != std::string_view::npos) {
      separator = c;
      break;
    }
  }
  std::string row = "0";
  bool in_blank = false;
  bool seen_field = false;  // Blanks before the first name separate nothing.
  for (const char c : header) {
    if (separator == ' ' && (c == ' ' || c == '\t')) {
      in_blank = seen_field;
      continue;
    }
    if (in_blank) row += " 0";
    in_blank = false;
    seen_field = true;
    if (c == separator) row += std::string(1, separator) + "0";
  }
  return row;
}

}  // namespace

LiveLine LiveLineReader::Read(std::string_view line) {
  const bool raw = line.substr(0, 4) == "Raw:";
  if (format_ == SamplesFormat::kMotionCal || (format_ == SamplesFormat::kAuto && raw) ||
      (options_.format == SamplesFormat::kMotionCal)) {
    return ReadMotionCal(line);
  }
  return ReadCsv(line);
}

LiveLine LiveLineReader::ReadMotionCal(std::string_view line) {
  LiveLine result;
  // Raw: is MotionCal's only sample line; Uni:, Cal1:, Cal2: and text are other lines, as in
  // the file reader. A Raw: later in a line is the rest of one cut off, as there too.
  if (line.substr(0, 4) != "Raw:") {
    if (line.find("Raw:") != std::string_view::npos) {
      result.kind = LiveLineKind::kBad;
      result.problem = "a Raw: that does not start its line (the end of a line cut off?)";
    }
    return result;
  }
  SampleTable table;
  SamplesCsvOptions options = options_;
  options.format = SamplesFormat::kMotionCal;
  const Status status = ReadMotionCalText(std::string(line) + "\n", "line", options, &table);
  if (!status.ok()) {
    result.kind = LiveLineKind::kBad;
    result.problem = Reason(status);
    return result;
  }
  if (table.values.empty()) return result;  // Cal1:, Uni:, a banner: another line.
  result.kind = LiveLineKind::kSample;
  result.value = table.values[0];
  if (!table.accel.empty() && !table.gyro.empty()) {
    result.has_imu = true;
    result.accel = table.accel[0];
    result.gyro = table.gyro[0];
  }
  if (format_ == SamplesFormat::kAuto) {
    format_ = SamplesFormat::kMotionCal;
    described_ = std::move(table);
  }
  return result;
}

LiveLine LiveLineReader::ReadCsv(std::string_view line) {
  LiveLine result;
  if (!StartsWithNumber(line)) {
    // A header line, when it names three field columns and no header came before; else text.
    if (!csv_header_.empty() || format_ != SamplesFormat::kAuto) return result;
    SampleTable table;
    SamplesCsvOptions options = options_;
    options.format = SamplesFormat::kCsv;
    // A header is good when a row of zeros under it reads as one sample.
    const std::string probe = std::string(line) + "\n" + ZerosRowFor(line) + "\n";
    if (ReadSamplesCsvText(probe, "line", options, &table).ok()) {
      csv_header_ = std::string(line);
      format_ = SamplesFormat::kCsv;
      described_ = std::move(table);
      result.kind = LiveLineKind::kHeader;
    }
    return result;
  }
  SampleTable table;
  SamplesCsvOptions options = options_;
  options.format = SamplesFormat::kCsv;
  const std::string text = csv_header_.empty() ? std::string(line) + "\n"
                                               : csv_header_ + "\n" + std::string(line) + "\n";
  const Status status = ReadSamplesCsvText(text, "line", options, &table);
  if (!status.ok() || table.values.size() != 1) {
    result.kind = LiveLineKind::kBad;
    result.problem = status.ok() ? "not one sample" : Reason(status);
    return result;
  }
  result.kind = LiveLineKind::kSample;
  result.value = table.values[0];
  if (format_ == SamplesFormat::kAuto || described_.columns[0].empty()) {
    format_ = SamplesFormat::kCsv;
    described_ = std::move(table);
  }
  return result;
}

void LiveLineReader::DescribeTable(SampleTable* table) const {
  table->format = described_.format;
  table->declared_ut_per_value = described_.declared_ut_per_value;
  table->columns = described_.columns;
  table->separator = described_.separator;
  table->accel_unit = described_.accel_unit;
  table->gyro_unit = described_.gyro_unit;
}

}  // namespace ironfit
