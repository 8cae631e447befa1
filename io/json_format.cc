#include "io/json_format.h"

namespace ironfit {
namespace {

// dump() throws on a string that is not UTF-8, which a file's bytes (an IMU id, a column or
// file name) could make, and a formatter must not abort the program: such bytes become U+FFFD,
// as a terminal shows them. Valid text is written unchanged.
std::string Dump(const nlohmann::ordered_json& value) {
  return value.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

bool IsFlat(const nlohmann::ordered_json& value) {
  if (!value.is_array()) return false;
  for (const auto& element : value) {
    if (element.is_structured()) return false;
  }
  return true;
}

void Append(const nlohmann::ordered_json& value, int depth, std::string* out) {
  const std::string indent(2 * (depth + 1), ' ');
  const std::string closing_indent(2 * depth, ' ');
  if (value.is_object() && !value.empty()) {
    *out += "{\n";
    bool first = true;
    for (const auto& [key, member] : value.items()) {
      if (!first) *out += ",\n";
      first = false;
      *out += indent + Dump(nlohmann::ordered_json(key)) + ": ";
      Append(member, depth + 1, out);
    }
    *out += "\n" + closing_indent + "}";
  } else if (value.is_array() && !value.empty() && !IsFlat(value)) {
    *out += "[\n";
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i > 0) *out += ",\n";
      *out += indent;
      Append(value[i], depth + 1, out);
    }
    *out += "\n" + closing_indent + "]";
  } else if (value.is_array()) {
    *out += "[";
    for (std::size_t i = 0; i < value.size(); ++i) *out += (i ? ", " : "") + Dump(value[i]);
    *out += "]";
  } else {
    *out += Dump(value);
  }
}

}  // namespace

std::string FormatJson(const nlohmann::ordered_json& document) {
  std::string out;
  Append(document, 0, &out);
  return out + "\n";
}

}  // namespace ironfit
