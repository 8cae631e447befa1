// A plain-text table with aligned columns: the first column left-aligned, the others
// right-aligned, widths measured in characters (UTF-8 code points, so "µT" is two wide).
#ifndef IRONFIT_REPORT_TEXT_TABLE_H_
#define IRONFIT_REPORT_TEXT_TABLE_H_

#include <string>
#include <vector>

namespace ironfit {

class TextTable {
 public:
  void AddRow(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  // Each line starts with indent and ends with "\n"; columns are two spaces apart.
  std::string Render(const std::string& indent = "") const;

 private:
  std::vector<std::vector<std::string>> rows_;
};

// Characters in a UTF-8 string.
std::size_t DisplayWidth(const std::string& text);

// A number with `decimals` digits after the point ("-0.000" prints as "0.000").
std::string FormatFixed(double value, int decimals);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_TEXT_TABLE_H_
