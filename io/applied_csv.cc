#include "io/applied_csv.h"

#include <glog/logging.h>

#include <cstdio>

namespace ironfit {
namespace {

// By AppliedFlag's value: kNone, kSaturated, kOutlier.
constexpr const char* kFlagNames[] = {"", "saturated", "outlier"};
static_assert(static_cast<int>(AppliedFlag::kOutlier) == 2, "kFlagNames follows AppliedFlag");

const char* FlagName(AppliedFlag flag) { return kFlagNames[static_cast<int>(flag)]; }

// The line as written, without its line end (and without a byte-order mark on line 1).
std::string_view Trimmed(std::string_view line, int64_t number) {
  if (number == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

}  // namespace

// The header and the rows are copied as they are: the reader accepted them as UTF-8 text
// (comments and blank lines, which it does not check, are left out), so the output is too.
std::string FormatAppliedCsv(std::string_view text, const SampleTable& table,
                             const std::vector<AppliedRow>& rows) {
  CHECK_EQ(rows.size(), table.values.size());
  const char separator = table.separator == ' ' ? ' ' : table.separator;
  const std::string sep(1, separator);
  std::string out;
  out.reserve(text.size() + rows.size() * 48);
  std::size_t row = 0;
  int64_t number = 0;
  std::size_t start = 0;
  char buffer[160];
  while (start < text.size() && (row < rows.size() || number < table.header_line)) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++number;
    const std::string_view line = Trimmed(text.substr(start, end - start), number);
    start = end + 1;
    if (number == table.header_line) {
      out.append(line);
      for (const char* name : {"cal_x_ut", "cal_y_ut", "cal_z_ut", "cal_norm_ut", "cal_flag"}) {
        out += sep + name;
      }
      out += '\n';
    } else if (row < rows.size() && number == table.LineOf(row)) {
      const AppliedRow& r = rows[row++];
      const Eigen::Vector3d& c = r.calibrated_ut;
      std::snprintf(buffer, sizeof(buffer), "%c%.6f%c%.6f%c%.6f%c%.6f%c%s", separator, c[0],
                    separator, c[1], separator, c[2], separator, c.norm(), separator,
                    FlagName(r.flag));
      out.append(line);
      out += buffer;
      out += '\n';
    }
  }
  CHECK_EQ(row, rows.size()) << "rows beyond the end of the text";
  return out;
}

}  // namespace ironfit
