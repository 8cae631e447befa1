#include "io/json_format.h"

#include <glog/logging.h>

#include <charconv>
#include <cmath>
#include <cstdint>

#include "common/utf8.h"

namespace ironfit {
namespace {

using Json = nlohmann::ordered_json;

// A copy with every string and key that is not well-formed UTF-8 written as PrintableUtf8
// shows it (bytes as \xNN).
Json Printable(const Json& value) {
  if (value.is_string()) {
    const std::string& text = value.get_ref<const std::string&>();
    return IsUtf8(text) ? value : Json(PrintableUtf8(text));
  }
  if (value.is_array()) {
    Json out = Json::array();
    for (const Json& element : value) out.push_back(Printable(element));
    return out;
  }
  if (value.is_object()) {
    Json out = Json::object();
    for (const auto& [key, member] : value.items()) {
      out[IsUtf8(key) ? key : PrintableUtf8(key)] = Printable(member);
    }
    return out;
  }
  return value;
}

// dump() throws on a string that is not UTF-8. The readers refuse such text, so this does not
// happen; should a string get past them (a bug), the file is still written, valid, with the
// bytes visibly escaped rather than silently replaced by U+FFFD, and the log says so: a last
// resort that keeps a formatter from aborting the program.
std::string Dump(const Json& value) {
  try {
    return value.dump();
  } catch (const Json::type_error& error) {
    LOG(ERROR) << "JSON text that is not UTF-8 written escaped (a reader let it through): "
               << PrintableUtf8(error.what(), 200);
    return Printable(value).dump();
  }
}

bool IsFlat(const nlohmann::ordered_json& value) {
  if (!value.is_array()) return false;
  for (const auto& element : value) {
    if (element.is_structured()) return false;
  }
  return true;
}

// Whether dump() writes `text` as itself between quotes: printable ASCII without '"' or '\\'.
bool NeedsNoEscapes(const std::string& text) {
  for (const char c : text) {
    if (c < 0x20 || c > 0x7e || c == '"' || c == '\\') return false;
  }
  return true;
}

// A string as dump() writes it; the common case (keys, names) without building a JSON value
// and a string for it, which was most of a service answer's formatting.
void AppendString(const std::string& text, std::string* out) {
  if (NeedsNoEscapes(text)) {
    out->push_back('"');
    out->append(text);
    out->push_back('"');
  } else {
    out->append(Dump(nlohmann::ordered_json(text)));
  }
}

// A number, boolean or null as dump() writes it, without dump(): each dump() of a scalar built
// a serializer and its shared output adapter, and for the few hundred numbers of a calibration
// file that was most of writing it. Floats through nlohmann's own shortest round-trip
// formatting (detail::to_chars, what dump() calls for a double), so the bytes are dump()'s;
// tests/json_format_test.cc compares them.
void AppendScalar(const nlohmann::ordered_json& value, std::string* out) {
  char buffer[64];  // dump()'s own number buffer is 64 bytes.
  char* end = buffer;
  switch (value.type()) {
    case Json::value_t::string:
      AppendString(value.get_ref<const std::string&>(), out);
      return;
    case Json::value_t::number_float: {
      const double x = value.get<double>();
      if (!std::isfinite(x)) {
        out->append("null");
        return;
      }
      end = nlohmann::detail::to_chars(buffer, buffer + sizeof(buffer), x);
      break;
    }
    case Json::value_t::number_integer:
      end = std::to_chars(buffer, buffer + sizeof(buffer), value.get<int64_t>()).ptr;
      break;
    case Json::value_t::number_unsigned:
      end = std::to_chars(buffer, buffer + sizeof(buffer), value.get<uint64_t>()).ptr;
      break;
    case Json::value_t::boolean:
      out->append(value.get<bool>() ? "true" : "false");
      return;
    case Json::value_t::null:
      out->append("null");
      return;
    default:  // Binary values and the rest: as dump() has them.
      out->append(Dump(value));
      return;
  }
  out->append(buffer, end);
}

// The document on one line, as dump() writes it (no spaces), by the same rules as AppendScalar.
void AppendCompact(const nlohmann::ordered_json& value, std::string* out) {
  if (value.is_object()) {
    out->push_back('{');
    bool first = true;
    for (const auto& [key, member] : value.items()) {
      if (!first) out->push_back(',');
      first = false;
      AppendString(key, out);
      out->push_back(':');
      AppendCompact(member, out);
    }
    out->push_back('}');
  } else if (value.is_array()) {
    out->push_back('[');
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i > 0) out->push_back(',');
      AppendCompact(value[i], out);
    }
    out->push_back(']');
  } else {
    AppendScalar(value, out);
  }
}

void Append(const nlohmann::ordered_json& value, int depth, std::string* out) {
  const std::size_t indent = 2 * (depth + 1);
  if (value.is_object() && !value.empty()) {
    out->append("{\n");
    bool first = true;
    for (const auto& [key, member] : value.items()) {
      if (!first) out->append(",\n");
      first = false;
      out->append(indent, ' ');
      AppendString(key, out);
      out->append(": ");
      Append(member, depth + 1, out);
    }
    out->push_back('\n');
    out->append(indent - 2, ' ');
    out->push_back('}');
  } else if (value.is_array() && !value.empty() && !IsFlat(value)) {
    out->append("[\n");
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i > 0) out->append(",\n");
      out->append(indent, ' ');
      Append(value[i], depth + 1, out);
    }
    out->push_back('\n');
    out->append(indent - 2, ' ');
    out->push_back(']');
  } else if (value.is_array()) {
    out->push_back('[');
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i > 0) out->append(", ");
      AppendScalar(value[i], out);
    }
    out->push_back(']');
  } else {
    AppendScalar(value, out);
  }
}

}  // namespace

std::string DumpJson(const nlohmann::ordered_json& document) {
  std::string out;
  AppendCompact(document, &out);
  return out;
}

std::string FormatJson(const nlohmann::ordered_json& document) {
  std::string out;
  Append(document, 0, &out);
  return out + "\n";
}

}  // namespace ironfit
