#include "io/csv_header.h"

#include <algorithm>

#include "common/utf8.h"
#include "io/csv_tokens.h"

namespace ironfit {
namespace csv {
namespace {

// Alias sets tried, in order, when --columns is not given; the first is the documented default.
// Names are compared without a unit ("x (µT)" is x); "magnetic field x" is phyphox's.
const std::vector<std::array<std::string, 3>>& ColumnAliases() {
  static const std::vector<std::array<std::string, 3>> aliases = {
      {"x", "y", "z"},
      {"mx", "my", "mz"},
      {"mag_x", "mag_y", "mag_z"},
      {"magx", "magy", "magz"},
      {"m_x", "m_y", "m_z"},
      {"bx", "by", "bz"},
      {"hx", "hy", "hz"},
      {"mag.x", "mag.y", "mag.z"},
      {"magnetic field x", "magnetic field y", "magnetic field z"}};
  return aliases;
}

// Names a sensor-id column has (SampleTable::suspected_imu_column), lower case.
bool LooksLikeSensorId(const std::string& lower_base) {
  for (const char* name : {"i", "instance", "imu", "id", "sensor", "device_id"}) {
    if (lower_base == name) return true;
  }
  return false;
}

// A name without a trailing unit in parentheses or brackets: "Magnetic field x (µT)" is
// "Magnetic field x". *unit (if given) gets the unit's text, "" for none.
std::string_view WithoutUnit(std::string_view name, std::string_view* unit = nullptr) {
  if (unit != nullptr) *unit = std::string_view();
  if (name.size() < 3 || (name.back() != ')' && name.back() != ']')) return name;
  const std::size_t open = name.rfind(name.back() == ')' ? '(' : '[');
  if (open == std::string_view::npos || open == 0) return name;
  if (unit != nullptr) *unit = Trim(name.substr(open + 1, name.size() - open - 2));
  return Trim(name.substr(0, open));
}

// µT per value for a unit's text; 0 for one that is not a magnetic field's. 1 G = 100 µT.
double MicroteslaPer(std::string_view unit) {
  const std::string lower = Lower(unit);
  struct Unit {
    const char* name;
    double ut;
  };
  static const Unit kUnits[] = {
      {"\xC2\xB5t", 1.0}, {"\xCE\xBCt", 1.0},  // MICRO SIGN and GREEK SMALL LETTER MU.
      {"ut", 1.0},        {"microtesla", 1.0}, {"mt", 1000.0},   {"nt", 0.001},
      {"g", 100.0},       {"gs", 100.0},       {"gauss", 100.0}, {"mg", 0.1},
      {"mgauss", 0.1},    {"milligauss", 0.1}};
  for (const Unit& known : kUnits) {
    if (lower == known.name) return known.ut;
  }
  return 0.0;
}

// A column number as --columns may give it: "1" for the first; 0 for text that is none.
std::size_t ColumnNumber(std::string_view text) {
  if (text.empty() || text.size() > 6) return 0;
  std::size_t number = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return 0;
    number = number * 10 + static_cast<std::size_t>(c - '0');
  }
  return number;
}

constexpr std::ptrdiff_t kNamedTwice = -2;

// The columns of one header, looked up as the options name them.
class Columns {
 public:
  Columns(const std::string& source, const SamplesCsvOptions& options, CsvHeader* header)
      : source_(source), options_(options), header_(header) {
    std::string list;
    for (const std::string& n : header->names) list += (list.empty() ? "" : ",") + n;
    shown_ = header->named
                 ? " in the header " + QuoteForMessage(list, 120)
                 : " (the file has no header line: its " + std::to_string(header->field_count) +
                       " columns are numbered from 1)";
  }

  // The column a flag names, regardless of case and of spaces around it: by its name, else by
  // its name without a unit, else by its number from 1 (a header name that is a number is
  // matched as a name first). -1 for none, kNamedTwice for a name that two columns have.
  std::ptrdiff_t Find(std::string_view name) const {
    const std::string wanted = Lower(Trim(name));
    std::ptrdiff_t found = FindBy(wanted, false);
    if (found == -1) found = FindBy(wanted, true);
    if (found != -1) return found;
    const std::size_t number = ColumnNumber(wanted);
    if (number >= 1 && number <= header_->field_count)
      return static_cast<std::ptrdiff_t>(number - 1);
    return -1;
  }
  Status ChooseFields();
  Status ChooseAccel();
  Status ChooseImuAndOverflow();
  void FindSuspectedImu();
  void FindDeclaredUnit();

 private:
  std::ptrdiff_t FindBy(const std::string& wanted, bool without_unit) const {
    std::ptrdiff_t found = -1;
    for (std::size_t i = 0; i < header_->names.size(); ++i) {
      const std::string_view name = header_->names[i];
      if (Lower(without_unit ? WithoutUnit(name) : name) == wanted) {
        if (found >= 0) return kNamedTwice;
        found = static_cast<std::ptrdiff_t>(i);
      }
    }
    return found;
  }
  bool IsField(std::ptrdiff_t index) const {
    const auto& fields = header_->field_index;
    return index >= 0 &&
           std::find(fields.begin(), fields.end(), static_cast<std::size_t>(index)) != fields.end();
  }
  bool IsAccel(std::ptrdiff_t index) const {
    const auto& accel = header_->accel_index;
    return header_->has_accel && index >= 0 &&
           std::find(accel.begin(), accel.end(), static_cast<std::size_t>(index)) != accel.end();
  }
  // Three columns named by a flag into *index, each found once and all different.
  Status ChooseThree(const std::string& what, const std::array<std::string, 3>& chosen,
                     std::array<std::size_t, 3>* index) const;
  Status Error(const std::string& message) const {
    return LineError(source_, header_->line, message);
  }

  const std::string& source_;
  const SamplesCsvOptions& options_;
  CsvHeader* header_;
  std::string shown_;  // " in the header 'a,b,c'", or what a file without one has.
};

Status Columns::ChooseThree(const std::string& what, const std::array<std::string, 3>& chosen,
                            std::array<std::size_t, 3>* index) const {
  for (int k = 0; k < 3; ++k) {
    const std::string shown = QuoteForMessage(Trim(chosen[k]));
    const std::ptrdiff_t found = Find(chosen[k]);
    if (found == kNamedTwice) return Error("column " + shown + " appears twice in the header");
    if (found < 0) return Error("no " + what + "column " + shown + shown_);
    (*index)[k] = static_cast<std::size_t>(found);
    for (int j = 0; j < k; ++j) {
      if ((*index)[j] == (*index)[k]) {
        return Error(QuoteForMessage(Trim(chosen[j])) + " and " + shown + " are the same column (" +
                     std::to_string(found + 1) + ")");
      }
    }
  }
  return Status::Ok();
}

// Which three columns hold the field of a file without a header, when --columns does not say.
Status ChooseUnnamedFields(const std::string& source, CsvHeader* header) {
  const std::size_t n = header->field_count;
  if (n == 3) {
    header->field_index = {0, 1, 2};
    return Status::Ok();
  }
  const std::string numbers =
      "this line holds numbers, not a header: " + std::to_string(n) + " columns";
  if (n < 3) {
    return LineError(source, header->line,
                     numbers +
                         ": a samples file needs three field columns (x, y, z), and a "
                         "first line naming the columns, such as x,y,z, if it has one");
  }
  // The field is most often last: after a time stamp, or after the accelerometer and gyroscope.
  const std::string last_three =
      std::to_string(n - 2) + "," + std::to_string(n - 1) + "," + std::to_string(n);
  return LineError(source, header->line,
                   numbers +
                       "; read without one, they are numbered from 1; say which "
                       "three hold the field, such as --columns=" +
                       last_three +
                       ", or add a first line naming the columns (x,y,z for the "
                       "field)");
}

Status Columns::ChooseFields() {
  std::array<std::string, 3> chosen;
  if (!options_.columns.empty()) {
    for (int k = 0; k < 3; ++k) chosen[k] = options_.columns[k];
  } else if (!header_->named) {
    return ChooseUnnamedFields(source_, header_);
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
      return Error("no field columns x,y,z (or mx,my,mz, mag_x,...)" + shown_ +
                   ": name them with --columns=X,Y,Z, or by number from 1, such as "
                   "--columns=2,3,4");
    }
    if (matches > 1) {
      return Error("the header has both " + matched_sets +
                   ": say which are the field with --columns=X,Y,Z");
    }
  }
  return ChooseThree("", chosen, &header_->field_index);
}

Status Columns::ChooseAccel() {
  if (options_.accel_columns.empty()) return Status::Ok();
  std::array<std::string, 3> chosen;
  for (int k = 0; k < 3; ++k) chosen[k] = options_.accel_columns[k];
  Status status = ChooseThree("accelerometer ", chosen, &header_->accel_index);
  if (!status.ok()) return status;
  header_->has_accel = true;
  for (std::size_t index : header_->accel_index) {
    if (IsField(static_cast<std::ptrdiff_t>(index))) {
      return Error("column " + QuoteForMessage(header_->names[index]) +
                   " cannot be both a field and an accelerometer column");
    }
  }
  return Status::Ok();
}

Status Columns::ChooseImuAndOverflow() {
  const std::vector<std::string>& names = header_->names;
  if (!options_.imu_column.empty()) {
    const std::string imu = QuoteForMessage(Trim(options_.imu_column));
    header_->imu_index = Find(options_.imu_column);
    if (header_->imu_index == kNamedTwice) return Error("column " + imu + " appears twice");
    if (header_->imu_index < 0) return Error("no IMU column " + imu + shown_);
    if (IsField(header_->imu_index) || IsAccel(header_->imu_index)) {
      return Error("column " + QuoteForMessage(names[header_->imu_index]) +
                   (IsField(header_->imu_index) ? " cannot be both a field and the IMU id"
                                                : " cannot be both an accelerometer column and "
                                                  "the IMU id"));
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
      header_->overflow_mask = Lower(WithoutUnit(names[index])) == "st2" ? 0x08 : 0;
      break;
    }
  }
  if (!options_.overflow_column.empty() && header_->overflow_index < 0) {
    return Error("no overflow column " + QuoteForMessage(Trim(options_.overflow_column)) + shown_);
  }
  // One column cannot be a field and the flag, or the IMU id and the flag.
  const std::ptrdiff_t overflow = header_->overflow_index;
  if (overflow >= 0 && (IsField(overflow) || IsAccel(overflow) || overflow == header_->imu_index)) {
    return Error("column " + QuoteForMessage(names[overflow]) +
                 " cannot be the overflow flag: it is " +
                 (IsField(overflow)   ? "a field column"
                  : IsAccel(overflow) ? "an accelerometer column"
                                      : "the IMU column"));
  }
  return Status::Ok();
}

// Only named columns, and only without --imu_column: the reader then collects the column's
// values (io/csv_rows.h), which costs nothing in a file without such a column.
void Columns::FindSuspectedImu() {
  if (!header_->named || !options_.imu_column.empty()) return;
  for (std::size_t i = 0; i < header_->names.size(); ++i) {
    const auto index = static_cast<std::ptrdiff_t>(i);
    if (IsField(index) || IsAccel(index) || index == header_->overflow_index) continue;
    if (LooksLikeSensorId(Lower(WithoutUnit(header_->names[i])))) {
      header_->suspect_imu_index = index;
      return;
    }
  }
}

// The unit is declared when the three field columns' names give the same known one.
void Columns::FindDeclaredUnit() {
  double ut_per_value[3];
  for (int k = 0; k < 3; ++k) {
    std::string_view unit;
    WithoutUnit(header_->field_name(k), &unit);
    ut_per_value[k] = MicroteslaPer(unit);
  }
  if (ut_per_value[0] == ut_per_value[1] && ut_per_value[1] == ut_per_value[2]) {
    header_->declared_ut_per_value = ut_per_value[0];
  }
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

// The fields of the first line split at `separator`: false with *error set when its quotes do
// not split; *numbers: every field is a number.
bool SplitFirstLine(std::string_view row, char separator, std::vector<std::string_view>* fields,
                    std::string* unquoted, std::size_t* count, bool* numbers, QuoteError* error) {
  *count = SplitRow(row, separator, fields, unquoted, error);
  if (error->kind != QuoteError::kNone) return false;
  *numbers = *count <= fields->size();
  for (std::size_t i = 0; *numbers && i < *count; ++i) {
    double ignored;
    *numbers = ParseNumber((*fields)[i], separator != ',', &ignored) == NumberError::kNone;
  }
  return true;
}

Status ParseHeader(std::string_view row, const std::string& source,
                   const SamplesCsvOptions& options, CsvHeader* header) {
  Status status = CheckHeaderIsText(row, source, header->line);
  if (!status.ok()) return status;
  std::vector<std::string_view> fields(4096);
  std::string unquoted;
  QuoteError quote_error;
  bool numbers = false;
  header->separator = DetectSeparator(row);
  if (!SplitFirstLine(row, header->separator, &fields, &unquoted, &header->field_count, &numbers,
                      &quote_error)) {
    return LineError(source, header->line, "the header's " + quote_error.Message());
  }
  // A first line of numbers with decimal commas ("1,5;2,5;3,5") splits at its semicolons.
  const char numbers_separator = DetectSeparator(row, /*numbers_first=*/true);
  std::vector<std::string_view> other(fields.size());
  std::string other_unquoted;  // Holds what `other`'s views may point into.
  if (!numbers && numbers_separator != header->separator) {
    std::size_t other_count = 0;
    bool other_numbers = false;
    if (SplitFirstLine(row, numbers_separator, &other, &other_unquoted, &other_count,
                       &other_numbers, &quote_error) &&
        other_numbers) {
      header->separator = numbers_separator;
      header->field_count = other_count;
      fields.assign(other.begin(), other.end());
      numbers = true;
    }
  }
  if (header->field_count > fields.size()) {
    return LineError(source, header->line,
                     "the header has " + std::to_string(header->field_count) +
                         " columns; at most " + std::to_string(fields.size()) +
                         " are read: is this a samples file?");
  }
  header->named = !numbers;
  for (std::size_t i = 0; i < header->field_count; ++i) {
    const std::string_view name = Trim(fields[i]);
    // Names go into the report, the calibration file and apply's output: text, as the rest.
    if (!IsUtf8(name)) {
      return LineError(source, header->line,
                       "column name " + QuoteForMessage(name) + " (column " +
                           std::to_string(i + 1) +
                           ") is not UTF-8 text (Latin-1? save the file as UTF-8)");
    }
    // Without a header, a column's name is its number: what --columns and apply name it by.
    header->names.push_back(numbers ? std::to_string(i + 1) : std::string(name));
  }
  Columns columns(source, options, header);
  status = columns.ChooseFields();
  if (status.ok()) status = columns.ChooseAccel();
  if (status.ok()) status = columns.ChooseImuAndOverflow();
  if (!status.ok()) return status;
  columns.FindSuspectedImu();
  columns.FindDeclaredUnit();
  // A decimal comma or runs of spaces need the general path.
  header->simple_rows = header->field_count == 3 && header->imu_index < 0 &&
                        header->overflow_index < 0 && !header->has_accel &&
                        header->suspect_imu_index < 0 && header->separator == ',';
  return Status::Ok();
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
    const std::size_t row_begin = begin;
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
    header->offset = row_begin;
    return ParseHeader(row, source, options, header);
  }
  return Status::Ok();
}

}  // namespace csv
}  // namespace ironfit
