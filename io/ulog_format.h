// PX4 ULog message formats: the text of a FORMAT ('F') message parsed into fields, and a
// format resolved into the byte layout of its data.
//
// Specification: PX4's "ULog File Format" (docs.px4.io, dev_log/ulog_file_format), sections
// "Data types" and "'F': Format Message". A format is `name:type field;type field;...`; a type
// is one of the basic types or the name of another format (nested, possibly defined later, never
// circular), with an optional fixed array length `type[n]`. Fields named `_padding...` are
// ignored; a trailing padding field is not logged, so data may be shorter by its size.
#ifndef IRONFIT_IO_ULOG_FORMAT_H_
#define IRONFIT_IO_ULOG_FORMAT_H_

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace ironfit {

// The basic types of the specification's "Data types" table; kNested names another format.
enum class UlogType {
  kNested,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat,
  kDouble,
  kBool,
  kChar
};

// Bytes of one value of a basic type; 0 for kNested.
uint32_t UlogTypeBytes(UlogType type);
bool UlogTypeIsNumber(UlogType type);  // The integers, float and double (not bool or char).

struct UlogField {
  std::string type_name;  // As written, without the array length: "float", "vehicle_status".
  UlogType type = UlogType::kNested;
  std::string name;
  uint32_t array_length = 0;  // 0: a single value; n: `type[n]`.

  bool IsPadding() const { return name.compare(0, 8, "_padding") == 0; }
};

struct UlogFormat {
  std::string name;
  std::vector<UlogField> fields;
  int64_t offset = 0;  // Byte of its FORMAT message in the file.
};

// Bounds that keep a hostile log's formats cheap: a message holds at most 65535 bytes, so a
// format larger than that can never be logged, and real formats nest a few levels deep.
inline constexpr uint32_t kMaxUlogFormatBytes = 65535;
inline constexpr int kMaxUlogNesting = 16;

// Parses the text of a FORMAT message. On error the message says what is wrong, without the
// file and offset (the reader adds them).
Status ParseUlogFormat(std::string_view text, UlogFormat* format);

// One top-level field of a resolved format: where its values are in the data.
struct UlogLayoutField {
  std::string name;
  UlogType type = UlogType::kNested;  // kNested: a nested format's bytes, not read as numbers.
  uint32_t offset_bytes = 0;
  uint32_t element_bytes = 0;
  uint32_t count = 1;  // Array length, or 1.
  bool is_array = false;
};

struct UlogLayout {
  std::vector<UlogLayoutField> fields;
  uint32_t size_bytes = 0;
  // size_bytes less a trailing padding field, which the logger may leave out of the data.
  uint32_t min_logged_bytes = 0;

  // The field named `name`, or nullptr.
  const UlogLayoutField* Find(std::string_view name) const;
};

// Resolves the format `name` against `formats` (nested types by name, at most kMaxUlogNesting
// deep, no cycles, at most kMaxUlogFormatBytes in all). On error the message names the format
// and field at fault, without the file.
Status ResolveUlogLayout(const std::map<std::string, UlogFormat, std::less<>>& formats,
                         const std::string& name, UlogLayout* layout);

// Element `element` of a number field of `data`, as a double (`data` must hold the field: the
// caller checked its size against the layout). Little-endian, read byte by byte (unaligned).
double ReadUlogNumber(std::string_view data, const UlogLayoutField& field, uint32_t element);
// The same element's bytes as an unsigned integer (exact, for ids).
uint64_t ReadUlogBits(std::string_view data, const UlogLayoutField& field, uint32_t element);
bool UlogTypeIsUnsigned(UlogType type);  // uint8_t .. uint64_t.

}  // namespace ironfit

#endif  // IRONFIT_IO_ULOG_FORMAT_H_
