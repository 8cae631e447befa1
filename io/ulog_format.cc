#include "io/ulog_format.h"

#include <cstring>
#include <set>

#include "common/utf8.h"

namespace ironfit {
namespace {

struct BasicType {
  const char* name;
  UlogType type;
};

// The specification's "Data types" table.
constexpr BasicType kBasicTypes[] = {
    {"int8_t", UlogType::kInt8},   {"uint8_t", UlogType::kUint8},
    {"int16_t", UlogType::kInt16}, {"uint16_t", UlogType::kUint16},
    {"int32_t", UlogType::kInt32}, {"uint32_t", UlogType::kUint32},
    {"int64_t", UlogType::kInt64}, {"uint64_t", UlogType::kUint64},
    {"float", UlogType::kFloat},   {"double", UlogType::kDouble},
    {"bool", UlogType::kBool},     {"char", UlogType::kChar},
};

bool IsAlnumOrUnderscore(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// "'F': Format Message": a message name is `a-zA-Z0-9_-/`, a field name `a-zA-Z0-9_`.
bool IsMessageName(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!IsAlnumOrUnderscore(c) && c != '-' && c != '/') return false;
  }
  return true;
}

bool IsFieldName(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!IsAlnumOrUnderscore(c)) return false;
  }
  return true;
}

// A decimal array length, 1..kMaxUlogFormatBytes (a longer array cannot be logged).
bool ParseArrayLength(std::string_view digits, uint32_t* length) {
  if (digits.empty() || digits.size() > 5) return false;
  uint32_t value = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return false;
    value = value * 10 + static_cast<uint32_t>(c - '0');
  }
  if (value == 0 || value > kMaxUlogFormatBytes) return false;
  *length = value;
  return true;
}

// One `type name` or `type[n] name`.
Status ParseField(std::string_view text, UlogField* field) {
  const std::size_t space = text.find(' ');
  if (space == std::string_view::npos) {
    return Status::BadInput("field " + QuoteForMessage(text) + " is not 'type name'");
  }
  std::string_view type = text.substr(0, space);
  const std::string_view name = text.substr(space + 1);
  if (!IsFieldName(name)) {
    return Status::BadInput("field " + QuoteForMessage(text) + ": " + QuoteForMessage(name) +
                            " is not a field name (letters, digits, _)");
  }
  const std::size_t bracket = type.find('[');
  if (bracket != std::string_view::npos) {
    if (type.back() != ']' || !ParseArrayLength(type.substr(bracket + 1, type.size() - bracket - 2),
                                                &field->array_length)) {
      return Status::BadInput("field " + QuoteForMessage(text) +
                              ": the array length is not a number from 1 to 65535");
    }
    type = type.substr(0, bracket);
  }
  if (!IsMessageName(type)) {
    return Status::BadInput("field " + QuoteForMessage(text) + ": " + QuoteForMessage(type) +
                            " is not a type name");
  }
  field->type_name = std::string(type);
  field->type = UlogType::kNested;
  for (const BasicType& basic : kBasicTypes) {
    if (type == basic.name) field->type = basic.type;
  }
  field->name = std::string(name);
  return Status::Ok();
}

// Sizes of formats by name, computed once each; `path` holds the formats being resolved, to
// find a cycle and to show it.
class SizeResolver {
 public:
  explicit SizeResolver(const std::map<std::string, UlogFormat, std::less<>>& formats)
      : formats_(formats) {}

  Status SizeOf(const std::string& name, uint32_t* bytes) {
    const auto known = sizes_.find(name);
    if (known != sizes_.end()) {
      *bytes = known->second;
      return Status::Ok();
    }
    const auto format = formats_.find(name);
    if (format == formats_.end()) {
      return Status::BadInput("no FORMAT message defines " + QuoteForMessage(name));
    }
    for (const std::string& open : path_) {
      if (open == name)
        return Status::BadInput("format " + Path() + " -> " + name + " nests itself");
    }
    if (static_cast<int>(path_.size()) >= kMaxUlogNesting) {
      return Status::BadInput("format " + Path() + " nests formats more than " +
                              std::to_string(kMaxUlogNesting) + " deep");
    }
    path_.push_back(name);
    uint64_t total = 0;
    for (const UlogField& field : format->second.fields) {
      uint32_t element = UlogTypeBytes(field.type);
      if (field.type == UlogType::kNested) {
        const Status status = SizeOf(field.type_name, &element);
        if (!status.ok()) return status;
      }
      total += uint64_t{element} * (field.array_length == 0 ? 1 : field.array_length);
      if (total > kMaxUlogFormatBytes) {
        return Status::BadInput("format " + QuoteForMessage(name) + " is more than the " +
                                std::to_string(kMaxUlogFormatBytes) + " bytes a message holds");
      }
    }
    path_.pop_back();
    sizes_[name] = static_cast<uint32_t>(total);
    *bytes = static_cast<uint32_t>(total);
    return Status::Ok();
  }

 private:
  std::string Path() const {
    std::string shown;
    for (const std::string& name : path_) shown += (shown.empty() ? "" : " -> ") + name;
    return shown;
  }

  const std::map<std::string, UlogFormat, std::less<>>& formats_;
  std::map<std::string, uint32_t> sizes_;
  std::vector<std::string> path_;
};

}  // namespace

uint32_t UlogTypeBytes(UlogType type) {
  switch (type) {
    case UlogType::kInt8:
    case UlogType::kUint8:
    case UlogType::kBool:
    case UlogType::kChar:
      return 1;
    case UlogType::kInt16:
    case UlogType::kUint16:
      return 2;
    case UlogType::kInt32:
    case UlogType::kUint32:
    case UlogType::kFloat:
      return 4;
    case UlogType::kInt64:
    case UlogType::kUint64:
    case UlogType::kDouble:
      return 8;
    case UlogType::kNested:
      break;
  }
  return 0;
}

bool UlogTypeIsUnsigned(UlogType type) {
  return type == UlogType::kUint8 || type == UlogType::kUint16 || type == UlogType::kUint32 ||
         type == UlogType::kUint64;
}

bool UlogTypeIsNumber(UlogType type) {
  return type != UlogType::kNested && type != UlogType::kBool && type != UlogType::kChar;
}

Status ParseUlogFormat(std::string_view text, UlogFormat* format) {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) {
    return Status::BadInput("format " + QuoteForMessage(text) + " has no ':' after its name");
  }
  const std::string_view name = text.substr(0, colon);
  if (!IsMessageName(name)) {
    return Status::BadInput(QuoteForMessage(name) + " is not a message name (a-z A-Z 0-9 _ - /)");
  }
  for (const BasicType& basic : kBasicTypes) {
    if (name == basic.name)
      return Status::BadInput("a format may not be named " + std::string(name));
  }
  format->name = std::string(name);
  format->fields.clear();
  std::set<std::string, std::less<>> names;
  std::string_view rest = text.substr(colon + 1);
  while (!rest.empty()) {
    const std::size_t end = rest.find(';');
    UlogField field;
    const Status status = ParseField(rest.substr(0, end), &field);
    if (!status.ok()) return Status::BadInput("format " + format->name + ": " + status.message());
    // Padding fields may repeat a name (they are never read); other names must find one field.
    if (!field.IsPadding() && !names.insert(field.name).second) {
      return Status::BadInput("format " + format->name + " has two fields named " + field.name);
    }
    format->fields.push_back(std::move(field));
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
  }
  if (format->fields.empty()) return Status::BadInput("format " + format->name + " has no fields");
  return Status::Ok();
}

const UlogLayoutField* UlogLayout::Find(std::string_view name) const {
  for (const UlogLayoutField& field : fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

Status ResolveUlogLayout(const std::map<std::string, UlogFormat, std::less<>>& formats,
                         const std::string& name, UlogLayout* layout) {
  SizeResolver resolver(formats);
  uint32_t total = 0;
  Status status = resolver.SizeOf(name, &total);
  if (!status.ok()) return status;
  // Every nested size is now known and the total is bounded, so the offsets below fit.
  layout->fields.clear();
  uint32_t offset = 0;
  uint32_t trailing_padding = 0;
  for (const UlogField& field : formats.find(name)->second.fields) {
    UlogLayoutField placed;
    placed.name = field.name;
    placed.type = field.type;
    placed.element_bytes = UlogTypeBytes(field.type);
    if (field.type == UlogType::kNested) resolver.SizeOf(field.type_name, &placed.element_bytes);
    placed.is_array = field.array_length != 0;
    placed.count = placed.is_array ? field.array_length : 1;
    placed.offset_bytes = offset;
    offset += placed.element_bytes * placed.count;
    trailing_padding = field.IsPadding() ? placed.element_bytes * placed.count : 0;
    layout->fields.push_back(std::move(placed));
  }
  layout->size_bytes = total;
  layout->min_logged_bytes = total - trailing_padding;
  return Status::Ok();
}

uint64_t ReadUlogBits(std::string_view data, const UlogLayoutField& field, uint32_t element) {
  const std::size_t at = field.offset_bytes + std::size_t{element} * field.element_bytes;
  uint64_t bits = 0;
  for (uint32_t i = 0; i < field.element_bytes && i < 8; ++i) {
    bits |= uint64_t{static_cast<unsigned char>(data[at + i])} << (8 * i);
  }
  return bits;
}

double ReadUlogNumber(std::string_view data, const UlogLayoutField& field, uint32_t element) {
  const uint64_t bits = ReadUlogBits(data, field, element);
  switch (field.type) {
    case UlogType::kInt8:
      return static_cast<int8_t>(bits);
    case UlogType::kInt16:
      return static_cast<int16_t>(bits);
    case UlogType::kInt32:
      return static_cast<int32_t>(bits);
    case UlogType::kInt64:
      return static_cast<double>(static_cast<int64_t>(bits));
    case UlogType::kFloat: {
      const uint32_t narrow = static_cast<uint32_t>(bits);
      float value;
      std::memcpy(&value, &narrow, sizeof(value));
      return value;
    }
    case UlogType::kDouble: {
      double value;
      std::memcpy(&value, &bits, sizeof(value));
      return value;
    }
    default:
      return static_cast<double>(bits);  // The unsigned integers, bool and char.
  }
}

}  // namespace ironfit
