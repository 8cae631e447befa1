// JSON text for people as well as programs: two-space indents, but arrays of numbers (vectors,
// and the rows of a matrix) on one line, so a calibration file reads like the math.
// nlohmann::json's dump() puts every array element on a line of its own.
//
// Strings are written as they are: what reaches a writer was read by a reader that accepts
// only well-formed UTF-8 (common/utf8.h), so the file holds the bytes the input held and
// `ironfit apply` finds the same column and IMU names.
#ifndef IRONFIT_IO_JSON_FORMAT_H_
#define IRONFIT_IO_JSON_FORMAT_H_

#include <nlohmann/json.hpp>
#include <string>

namespace ironfit {

// The document followed by a newline. Numbers keep dump()'s round-trip precision.
std::string FormatJson(const nlohmann::ordered_json& document);

// The document on one line (as dump() writes it), with FormatJson's rule for strings.
std::string DumpJson(const nlohmann::ordered_json& document);

}  // namespace ironfit

#endif  // IRONFIT_IO_JSON_FORMAT_H_
