#include "io/csv_header.h"

#include <algorithm>

#include "common/utf8.h"
#include "io/csv_tokens.h"

namespace ironfit {
namespace csv {
namespace {

// Alias sets tried, in order, when --columns is not given; the first is the documented default.
const std::vector<std::array<std::string, 3>>& ColumnAliases() {
  static const std::vector<std::array<std::string, 3>> aliases = {
      {"x", "y", "z"},          {"mx", "my", "mz"},         {"mag_x", "mag_y", "mag_z"},
      {"magx", "magy", "magz"}, {"m_x", "m_y", "m_z"},      {"bx", "by", "bz"},
      {"hx", "hy", "hz"},       {"mag.x", "mag.y", "mag.z"}};
  return aliases;
}

constexpr std::ptrdiff_t kNamedTwice = -2;

// The columns of one header, looked up as the options name them.
class Columns {
 public:
  Columns(const std::string& source, const SamplesCsvOptions& options, CsvHeader* header)
      : source_(source), options_(options), header_(header) {
    std::string list;
    for (const std::string& n : header->names) list += (list.empty() ? "" : ",") + n;
    shown_ = QuoteForMessage(list, 120);
  }

  // The index of the column of that name regardless of case, -1 for none, kNamedTwice.
  std::ptrdiff_t Find(const std::string& name) const {
    const std::string wanted = Lower(name);
    std::ptrdiff_t found = -1;
    for (std::size_t i = 0; i < header_->names.size(); ++i) {
      if (Lower(header_->names[i]) == wanted) {
        if (found >= 0) return kNamedTwice;
        found = static_cast<std::ptrdiff_t>(i);
      }
    }
    return found;
  }
  Status ChooseFields();
  Status ChooseImuAndOverflow();

 private:
  Status Error(const std::string& message) const {
    return LineError(source_, header_->line, message);
  }

  const std::string& source_;
  const SamplesCsvOptions& options_;
  CsvHeader* header_;
  std::string shown_;  // The header as messages show it.
};

Status Columns::ChooseFields() {
  std::array<std::string, 3> chosen;
  if (!options_.columns.empty()) {
    for (int k = 0; k < 3; ++k) chosen[k] = options_.columns[k];
  } else {
    int matches = 0;
    std::string matched_sets;
    for (const auto& set : ColumnAliases()) {
      if (Find(set[0]) != -1 && Find(set[1]) != -1 && Find(set[2]) != -1) {
        if (matches == 0) chosen = set;
        matched_sets += (matches ? " and " : "") + set[0] + "," + set[1] + "," + set[2];
        ++matches;
      }
    }
    if (matches == 0) {
      return Error("no field columns x,y,z (or mx,my,mz, mag_x,...) in the header " + shown_ +
                   ": name them with --columns=X,Y,Z");
    }
    if (matches > 1) {
      return Error("the header has both " + matched_sets +
                   ": say which are the field with --columns=X,Y,Z");
    }
  }
  for (int k = 0; k < 3; ++k) {
    const std::ptrdiff_t index = Find(chosen[k]);
    if (index == kNamedTwice) {
      return Error("column " + QuoteForMessage(chosen[k]) + " appears twice in the header");
    }
    if (index < 0)
      return Error("no column " + QuoteForMessage(chosen[k]) + " in the header " + shown_);
    header_->field_index[k] = static_cast<std::size_t>(index);
  }
  return Status::Ok();
}

Status Columns::ChooseImuAndOverflow() {
  const std::vector<std::string>& names = header_->names;
  const auto& fields = header_->field_index;
  auto is_field = [&fields](std::ptrdiff_t index) {
    return index >= 0 &&
           std::find(fields.begin(), fields.end(), static_cast<std::size_t>(index)) != fields.end();
  };
  if (!options_.imu_column.empty()) {
    const std::string imu = QuoteForMessage(options_.imu_column);
    header_->imu_index = Find(options_.imu_column);
    if (header_->imu_index == kNamedTwice) return Error("column " + imu + " appears twice");
    if (header_->imu_index < 0) return Error("no IMU column " + imu + " in the header " + shown_);
    if (is_field(header_->imu_index)) {
      return Error("column " + QuoteForMessage(names[header_->imu_index]) +
                   " cannot be both a field and the IMU id");
    }
  }
  std::vector<std::string> candidates;
  if (!options_.overflow_column.empty()) {
    candidates.push_back(options_.overflow_column);
  } else if (options_.find_overflow_column) {
    candidates = {"hofl", "st2", "ovl"};  // ovl: the QMC5883L's OVL flag, 0/1.
  }
  for (const std::string& candidate : candidates) {
    const std::ptrdiff_t index = Find(candidate);
    if (index >= 0) {
      header_->overflow_index = index;
      // ST2 is the AK8963 status byte: HOFL is its bit 3.
      header_->overflow_mask = Lower(candidate) == "st2" ? 0x08 : 0;
      break;
    }
  }
  if (!options_.overflow_column.empty() && header_->overflow_index < 0) {
    return Error("no overflow column " + QuoteForMessage(options_.overflow_column) +
                 " in the header " + shown_);
  }
  // One column cannot be a field and the flag, or the IMU id and the flag.
  const std::ptrdiff_t overflow = header_->overflow_index;
  if (overflow >= 0 && (is_field(overflow) || overflow == header_->imu_index)) {
    return Error("column " + QuoteForMessage(names[overflow]) +
                 " cannot be the overflow flag: it is " +
                 (is_field(overflow) ? "a field column" : "the IMU column"));
  }
  return Status::Ok();
}

// Control characters (other than tab) or the bytes FF and FE, which no text holds: a binary
// file, or a serial log caught mid-byte.
Status CheckHeaderIsText(std::string_view row, const std::string& source, int64_t line) {
  const std::size_t binary = std::count_if(row.begin(), row.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return (u < 0x20 && u != '\t') || u == 0x7f || u == 0xff || u == 0xfe;
  });
  if (binary > 0) {
    return LineError(source, line,
                     "the header holds " + std::to_string(binary) +
                         (binary == 1 ? " binary (control) byte" : " binary (control) bytes") +
                         ": this is not a CSV text file, or its first line is garbage (cut it "
                         "off)");
  }
  return Status::Ok();
}

Status ParseHeader(std::string_view row, const std::string& source,
                   const SamplesCsvOptions& options, CsvHeader* header) {
  Status status = CheckHeaderIsText(row, source, header->line);
  if (!status.ok()) return status;
  header->separator = DetectSeparator(row);
  std::vector<std::string_view> fields(4096);
  header->field_count = Split(row, header->separator, &fields);
  if (header->field_count > fields.size()) {
    return LineError(source, header->line,
                     "the header has " + std::to_string(header->field_count) +
                         " columns; at most " + std::to_string(fields.size()) +
                         " are read: is this a samples file?");
  }
  bool all_numeric = true;
  for (std::size_t i = 0; i < header->field_count; ++i) {
    const std::string_view name = Trim(fields[i]);
    // Names go into the report, the calibration file and apply's output: text, as the rest.
    if (!IsUtf8(name)) {
      return LineError(source, header->line,
                       "column name " + QuoteForMessage(name) + " (column " +
                           std::to_string(i + 1) +
                           ") is not UTF-8 text (Latin-1? save the file as UTF-8)");
    }
    header->names.emplace_back(name);
    double ignored;
    if (ParseNumber(fields[i], header->separator != ',', &ignored) != NumberError::kNone) {
      all_numeric = false;
    }
  }
  if (all_numeric) {
    return LineError(source, header->line,
                     "this line holds numbers, not a header: add a first line naming the "
                     "columns, such as x,y,z");
  }
  Columns columns(source, options, header);
  status = columns.ChooseFields();
  if (status.ok()) status = columns.ChooseImuAndOverflow();
  // A decimal comma or runs of spaces need the general path.
  header->simple_rows = status.ok() && header->field_count == 3 && header->imu_index < 0 &&
                        header->overflow_index < 0 && header->separator == ',';
  return status;
}

}  // namespace

Status FindCsvHeader(std::string_view text, const std::string& source,
                     const SamplesCsvOptions& options, int64_t* line_in_out,
                     std::size_t* begin_in_out, bool* found, CsvHeader* header) {
  int64_t& line = *line_in_out;
  std::size_t& begin = *begin_in_out;
  *found = false;
  // Windows' "Unicode" text: every other byte is a NUL, which would read as a binary file.
  if (begin == 0 && (text.substr(0, 2) == "\xFF\xFE" || text.substr(0, 2) == "\xFE\xFF")) {
    return LineError(source, 1,
                     "UTF-16 text (byte-order mark " +
                         std::string(text[0] == '\xFF' ? "FF FE" : "FE FF") +
                         "): save the file as UTF-8");
  }
  while (begin < text.size()) {
    // The line end is looked for no further than a line may be long: a file of no line ends
    // (a disk image, /dev/zero) is not scanned to its end.
    const std::string_view window = text.substr(begin, kMaxLineBytes + 1);
    const std::size_t newline = window.find('\n');
    const std::size_t end =
        newline == std::string_view::npos ? begin + window.size() : begin + newline;
    ++line;
    std::string_view row = text.substr(begin, end - begin);
    begin = std::min(text.size(), end + 1);
    // A carriage return before the line's end: the lines end in CR alone (classic Mac OS, some
    // serial terminals), and the whole file reads as one line. Said before the line's length.
    const std::size_t cr = row.substr(0, kMaxLineBytes).find('\r');
    if (cr != std::string_view::npos && cr + 1 < row.size()) {
      return LineError(source, line,
                       "lines end in a bare carriage return (CR without LF): convert the line "
                       "ends to LF or CRLF");
    }
    if (row.size() > kMaxLineBytes) {
      return LineError(
          source, line,
          "line is longer than " + std::to_string(kMaxLineBytes) + " bytes: not a samples CSV?");
    }
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (IsSkipped(row)) continue;
    *found = true;
    *header = CsvHeader();
    header->line = line;
    return ParseHeader(row, source, options, header);
  }
  return Status::Ok();
}

}  // namespace csv
}  // namespace ironfit
