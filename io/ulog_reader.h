// Reading a PX4 ULog file (.ulg) at the level of the format: the header, the definitions and
// the data messages, checked, without interpreting any topic (io/ulog_samples.h picks the
// magnetometer's).
//
// Written from PX4's "ULog File Format" (docs.px4.io, dev_log/ulog_file_format) rather than
// taken from a library: Debian packages no ULog reader for C++, and this one has to refuse a
// hostile file with its byte offset, within bounded memory, which pyulog and ulog_cpp do not
// promise. Sections of the specification it follows:
//  - "Header Section": 16 bytes, the magic "ULog" 0x01 0x12 0x35, a version (any is read, as
//    "Requirements for Parsers" asks), the start time in microseconds. Little-endian.
//  - "Definition & Data Section Message Header": uint16 msg_size (without the 3-byte header),
//    uint8 msg_type; a message of an unknown type is skipped by its size.
//  - "'B': Flag Bits Message": first, if present (logs of version 1 may lack it); at least 40
//    bytes, more ignored. An incompatible flag other than DATA_APPENDED refuses the log. With
//    DATA_APPENDED, each non-zero appended offset starts a run of messages; the run before it
//    may end inside a message (a log cut off, then appended to), which is discarded.
//  - 'F' formats (io/ulog_format.h); 'I', 'M', 'P', 'Q' checked for their key length and
//    counted; 'A' subscriptions (multi_id, msg_id, topic: a defined format, resolved when the
//    definitions are read); 'R'; 'D' data of a subscribed msg_id and of its format's size (or
//    less a trailing padding field); 'L', 'C', 'S', 'O' checked for their sizes and counted.
// A log that ends inside a message is refused: the samples would be a silent prefix of the
// recording (the specification lets a reader discard the last message; ironfit prefers to say).
#ifndef IRONFIT_IO_ULOG_READER_H_
#define IRONFIT_IO_ULOG_READER_H_

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "io/ulog_format.h"

namespace ironfit {

inline constexpr std::size_t kUlogHeaderBytes = 16;
inline constexpr std::size_t kUlogMessageHeaderBytes = 3;
// Fields of all formats together: real logs have a few thousand; the bound keeps the memory of
// a hostile log's formats (each field a few bytes of text, a few dozen parsed) in check.
inline constexpr std::size_t kMaxUlogFields = std::size_t{1} << 18;

struct UlogSubscription {
  uint16_t msg_id = 0;
  uint8_t multi_id = 0;
  std::string topic;
  int64_t offset = 0;  // Byte of its 'A' message.
  int64_t data_messages = 0;
  bool removed = false;  // An 'R' message ended it.
};

// How many messages of each kind the log holds, other than formats, subscriptions and data.
struct UlogCounts {
  int64_t info = 0;                // 'I'
  int64_t info_multiple = 0;       // 'M'
  int64_t parameters = 0;          // 'P'
  int64_t default_parameters = 0;  // 'Q'
  int64_t logged_strings = 0;      // 'L' and 'C'
  int64_t syncs = 0;               // 'S'
  int64_t dropouts = 0;            // 'O'
  int64_t dropout_ms = 0;          // Their durations, summed.
  int64_t unknown = 0;             // Of a type the specification does not define.
  int64_t data = 0;                // 'D'
};

struct UlogLog {
  uint8_t version = 0;
  uint64_t start_time_us = 0;
  bool has_flag_bits = false;
  std::array<uint8_t, 8> compat_flags{};
  std::array<uint8_t, 8> incompat_flags{};
  std::vector<uint64_t> appended_offsets;  // The non-zero ones, with DATA_APPENDED.
  // Bytes of messages cut off where appended data starts, discarded.
  int64_t discarded_bytes = 0;
  std::map<std::string, UlogFormat, std::less<>> formats;
  // The layout of each subscribed topic, once per topic whatever its number of instances.
  std::map<std::string, UlogLayout, std::less<>> layouts;
  std::map<uint16_t, UlogSubscription> subscriptions;  // By msg_id.
  UlogCounts counts;
  // [begin, end) byte ranges that hold whole messages, in file order.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
};

// Reads and checks the whole log. Messages begin "SOURCE: byte N: ", N the offset of the
// message at fault (source shown as by PrintableUtf8). On error the log is left unspecified.
Status ReadUlog(std::string_view bytes, const std::string& source_name, UlogLog* log);

// A data message of a log that ReadUlog accepted.
struct UlogData {
  const UlogSubscription* subscription = nullptr;
  const UlogLayout* layout = nullptr;  // Its topic's: the data holds at least min_logged_bytes.
  std::string_view data;               // Without the msg_id.
  int64_t offset = 0;                  // Byte of the 'D' message.
};

// Calls `visit` for each data message of the msg_ids in `wanted`, in file order, until it
// returns an error, which is returned. `bytes` and `log` as ReadUlog read them.
Status ForEachUlogData(std::string_view bytes, const UlogLog& log,
                       const std::vector<uint16_t>& wanted,
                       const std::function<Status(const UlogData&)>& visit);

}  // namespace ironfit

#endif  // IRONFIT_IO_ULOG_READER_H_
