#include "io/ulog_reader.h"

#include <string>

#include "common/utf8.h"

namespace ironfit {
namespace {

constexpr char kMagic[] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
// "'B': Flag Bits Message": compat_flags[8], incompat_flags[8], appended_offsets[3].
constexpr std::size_t kFlagBitsBytes = 40;
constexpr uint8_t kDataAppended = 1;  // incompat_flags[0], bit 0.

uint64_t LittleEndian(std::string_view bytes, std::size_t at, int width) {
  uint64_t value = 0;
  for (int i = 0; i < width; ++i) {
    value |= uint64_t{static_cast<unsigned char>(bytes[at + i])} << (8 * i);
  }
  return value;
}

uint16_t U16(std::string_view bytes, std::size_t at) {
  return static_cast<uint16_t>(LittleEndian(bytes, at, 2));
}

std::string Hex(uint8_t byte) {
  static const char kHex[] = "0123456789abcdef";
  return std::string("0x") + kHex[byte >> 4] + kHex[byte & 15];
}

// A message type as a message shows it: 'D', or 0x00 for a byte that is not printable.
std::string TypeText(uint8_t type) {
  if (type >= 0x21 && type < 0x7f) return std::string("'") + static_cast<char>(type) + "'";
  return Hex(type);
}

using MessageVisitor = std::function<Status(uint8_t type, std::size_t offset, std::string_view)>;

// Each whole message of [begin, end) in turn. A message that runs past `end` is refused when
// `end` is the end of the file; where appended data starts at `end`, the log was cut off inside
// that message before the data was appended, and the rest of the run is discarded.
Status WalkRun(std::string_view bytes, std::size_t begin, std::size_t end, const std::string& shown,
               int64_t* discarded, const MessageVisitor& visit) {
  const bool file_end = end == bytes.size();
  std::size_t at = begin;
  while (at < end) {
    const auto fail = [&](const std::string& what) {
      return Status::BadInput(shown + ": byte " + std::to_string(at) + ": " + what +
                              " runs past the end of the file (" + std::to_string(bytes.size()) +
                              " bytes)");
    };
    if (end - at < kUlogMessageHeaderBytes) {
      if (file_end) return fail("a message header");
      break;
    }
    const std::size_t size = U16(bytes, at);
    const uint8_t type = static_cast<uint8_t>(bytes[at + 2]);
    if (end - at - kUlogMessageHeaderBytes < size) {
      if (file_end) {
        return fail("message " + TypeText(type) + " of " + std::to_string(size) + " bytes");
      }
      break;
    }
    const Status status = visit(type, at, bytes.substr(at + kUlogMessageHeaderBytes, size));
    if (!status.ok()) return status;
    at += kUlogMessageHeaderBytes + size;
  }
  *discarded += static_cast<int64_t>(end - at);
  return Status::Ok();
}

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& source_name, UlogLog* log)
      : bytes_(bytes), shown_(PrintableUtf8(source_name)), log_(log) {}

  Status Read() {
    *log_ = UlogLog();
    Status status = ReadHeader();
    if (!status.ok()) return status;
    status = ReadFlagBits();
    if (!status.ok()) return status;
    const MessageVisitor visit = [this](uint8_t type, std::size_t offset, std::string_view body) {
      return OnMessage(type, offset, body);
    };
    for (const auto& [begin, end] : log_->runs) {
      status = WalkRun(bytes_, begin, end, shown_, &log_->discarded_bytes, visit);
      if (!status.ok()) return status;
    }
    return Status::Ok();
  }

 private:
  Status Fail(std::size_t offset, const std::string& what) const {
    return Status::BadInput(shown_ + ": byte " + std::to_string(offset) + ": " + what);
  }

  Status ReadHeader() {
    if (bytes_.size() < kUlogHeaderBytes) {
      return Fail(0, "the 16-byte ULog header runs past the end of the file (" +
                         std::to_string(bytes_.size()) + " bytes)");
    }
    if (bytes_.substr(0, sizeof(kMagic)) != std::string_view(kMagic, sizeof(kMagic))) {
      return Fail(0, "not a ULog file (it does not start with the ULog magic bytes)");
    }
    log_->version = static_cast<uint8_t>(bytes_[7]);
    log_->start_time_us = LittleEndian(bytes_, 8, 8);
    log_->runs = {{kUlogHeaderBytes, bytes_.size()}};
    return Status::Ok();
  }

  // The flag bits message, when the first message is one: it says where the runs are.
  Status ReadFlagBits() {
    const std::size_t at = kUlogHeaderBytes;
    if (bytes_.size() - at < kUlogMessageHeaderBytes || bytes_[at + 2] != 'B') return Status::Ok();
    const std::size_t size = U16(bytes_, at);
    const std::size_t body = at + kUlogMessageHeaderBytes;
    if (bytes_.size() - body < size) return Status::Ok();  // WalkRun says it runs past the end.
    if (size < kFlagBitsBytes) {
      return Fail(at, "the flag bits message has " + std::to_string(size) +
                          " bytes, fewer than the 40 it must have");
    }
    log_->has_flag_bits = true;
    for (int i = 0; i < 8; ++i) {
      log_->compat_flags[i] = static_cast<uint8_t>(bytes_[body + i]);
      log_->incompat_flags[i] = static_cast<uint8_t>(bytes_[body + 8 + i]);
      const uint8_t unknown = log_->incompat_flags[i] & (i == 0 ? ~kDataAppended : 0xff);
      if (unknown != 0) {
        return Fail(at, "incompatible flag bits " + Hex(unknown) + " of byte " + std::to_string(i) +
                            " are set: the log uses a ULog feature this reader does not know");
      }
    }
    if ((log_->incompat_flags[0] & kDataAppended) == 0) return Status::Ok();
    const std::size_t definitions_from = body + size;
    std::size_t previous = definitions_from;
    for (int i = 0; i < 3; ++i) {
      const uint64_t offset = LittleEndian(bytes_, body + 16 + 8 * i, 8);
      if (offset == 0) continue;
      if (offset < previous || offset > bytes_.size()) {
        return Fail(at, "appended data offset " + std::to_string(offset) + " is not between byte " +
                            std::to_string(previous) + " and the end of the file (" +
                            std::to_string(bytes_.size()) + " bytes)");
      }
      log_->appended_offsets.push_back(offset);
      log_->runs.back().second = static_cast<std::size_t>(offset);
      log_->runs.emplace_back(static_cast<std::size_t>(offset), bytes_.size());
      previous = static_cast<std::size_t>(offset);
    }
    return Status::Ok();
  }

  Status OnMessage(uint8_t type, std::size_t offset, std::string_view body) {
    switch (type) {
      case 'B':
        if (offset == kUlogHeaderBytes) return Status::Ok();  // Read by ReadFlagBits.
        return Fail(offset, "a flag bits message that is not the first message");
      case 'F':
        return OnFormat(offset, body);
      case 'I':
        return CountKeyed(offset, body, 1, "information", &log_->counts.info);
      case 'M':
        return CountKeyed(offset, body, 2, "information", &log_->counts.info_multiple);
      case 'P':
        return CountKeyed(offset, body, 1, "parameter", &log_->counts.parameters);
      case 'Q':
        return CountKeyed(offset, body, 2, "parameter", &log_->counts.default_parameters);
      case 'A':
        return OnSubscription(offset, body);
      case 'R':
        return OnRemove(offset, body);
      case 'D':
        return OnData(offset, body);
      case 'L':
        return Count(offset, body, 9, "logged string", &log_->counts.logged_strings);
      case 'C':
        return Count(offset, body, 11, "tagged logged string", &log_->counts.logged_strings);
      case 'S':
        return Count(offset, body, 8, "synchronization", &log_->counts.syncs);
      case 'O': {
        const Status status = Count(offset, body, 2, "dropout", &log_->counts.dropouts);
        if (status.ok()) log_->counts.dropout_ms += U16(body, 0);
        return status;
      }
      default:
        // "Requirements for Parsers": unknown messages are ignored.
        ++log_->counts.unknown;
        return Status::Ok();
    }
  }

  Status Count(std::size_t offset, std::string_view body, std::size_t least, const char* what,
               int64_t* count) {
    if (body.size() < least) {
      return Fail(offset, std::string("a ") + what + " message of " + std::to_string(body.size()) +
                              " bytes, fewer than the " + std::to_string(least) + " it must have");
    }
    ++*count;
    return Status::Ok();
  }

  // 'I', 'M', 'P', 'Q': `before` bytes, then key_len, the key and the value.
  Status CountKeyed(std::size_t offset, std::string_view body, std::size_t before, const char* what,
                    int64_t* count) {
    Status status = Count(offset, body, before, what, count);
    if (!status.ok()) return status;
    const std::size_t key_bytes = static_cast<unsigned char>(body[before - 1]);
    if (body.size() - before < key_bytes) {
      return Fail(offset, std::string("the key of a ") + what + " message (" +
                              std::to_string(key_bytes) + " bytes) runs past its end (" +
                              std::to_string(body.size()) + " bytes)");
    }
    return Status::Ok();
  }

  Status OnFormat(std::size_t offset, std::string_view body) {
    UlogFormat format;
    Status status = ParseUlogFormat(body, &format);
    if (!status.ok()) return Fail(offset, status.message());
    field_count_ += format.fields.size();
    if (field_count_ > kMaxUlogFields) {
      return Fail(offset, "the formats have more than " + std::to_string(kMaxUlogFields) +
                              " fields in all");
    }
    format.offset = static_cast<int64_t>(offset);
    const auto [known, added] = log_->formats.emplace(format.name, format);
    if (!added) {
      return Fail(offset, "a second format named " + format.name + " (the first is at byte " +
                              std::to_string(known->second.offset) + ")");
    }
    return Status::Ok();
  }

  // The topic's format is resolved here: "Definitions Section" ends before the first
  // subscription, so every format it uses is known by now.
  Status OnSubscription(std::size_t offset, std::string_view body) {
    if (body.size() < 4) return Fail(offset, "a subscription message without a topic name");
    UlogSubscription subscription;
    subscription.multi_id = static_cast<uint8_t>(body[0]);
    subscription.msg_id = U16(body, 1);
    subscription.topic = std::string(body.substr(3));
    subscription.offset = static_cast<int64_t>(offset);
    const auto known = log_->subscriptions.find(subscription.msg_id);
    if (known != log_->subscriptions.end()) {
      return Fail(offset, "msg_id " + std::to_string(subscription.msg_id) +
                              " is subscribed a second time (first at byte " +
                              std::to_string(known->second.offset) + ")");
    }
    if (log_->layouts.find(subscription.topic) == log_->layouts.end()) {
      UlogLayout layout;
      const Status status = ResolveUlogLayout(log_->formats, subscription.topic, &layout);
      if (!status.ok()) {
        return Fail(offset, "subscription to " + QuoteForMessage(subscription.topic) + ": " +
                                status.message());
      }
      log_->layouts.emplace(subscription.topic, std::move(layout));
    }
    layout_of_[subscription.msg_id] = &log_->layouts.find(subscription.topic)->second;
    log_->subscriptions.emplace(subscription.msg_id, std::move(subscription));
    return Status::Ok();
  }

  Status OnRemove(std::size_t offset, std::string_view body) {
    if (body.size() < 2) return Fail(offset, "an unsubscription message without a msg_id");
    const auto known = log_->subscriptions.find(U16(body, 0));
    if (known != log_->subscriptions.end()) known->second.removed = true;
    return Status::Ok();
  }

  Status OnData(std::size_t offset, std::string_view body) {
    if (body.size() < 2) return Fail(offset, "a data message without a msg_id");
    const uint16_t msg_id = U16(body, 0);
    const UlogLayout* layout = layout_of_[msg_id];
    if (layout == nullptr) {
      return Fail(offset, "a data message for msg_id " + std::to_string(msg_id) +
                              ", which no earlier subscription message names");
    }
    const std::size_t data_bytes = body.size() - 2;
    if (data_bytes < layout->min_logged_bytes || data_bytes > layout->size_bytes) {
      const UlogSubscription& subscription = log_->subscriptions.at(msg_id);
      return Fail(offset, "a data message of " + subscription.topic + " with " +
                              std::to_string(data_bytes) + " bytes of data; its format has " +
                              std::to_string(layout->size_bytes) + " (" +
                              std::to_string(layout->min_logged_bytes) +
                              " without trailing padding)");
    }
    ++log_->subscriptions.at(msg_id).data_messages;
    ++log_->counts.data;
    return Status::Ok();
  }

  std::string_view bytes_;
  std::string shown_;
  UlogLog* log_;
  std::size_t field_count_ = 0;
  // By msg_id, for the data messages: nullptr where none is subscribed.
  std::vector<const UlogLayout*> layout_of_ = std::vector<const UlogLayout*>(65536, nullptr);
};

}  // namespace

Status ReadUlog(std::string_view bytes, const std::string& source_name, UlogLog* log) {
  return Reader(bytes, source_name, log).Read();
}

Status ForEachUlogData(std::string_view bytes, const UlogLog& log,
                       const std::vector<uint16_t>& wanted,
                       const std::function<Status(const UlogData&)>& visit) {
  std::vector<const UlogSubscription*> chosen(65536, nullptr);
  for (uint16_t msg_id : wanted) {
    const auto known = log.subscriptions.find(msg_id);
    if (known != log.subscriptions.end()) chosen[msg_id] = &known->second;
  }
  const MessageVisitor on_message = [&](uint8_t type, std::size_t offset, std::string_view body) {
    if (type != 'D') return Status::Ok();
    UlogData data;
    data.subscription = chosen[U16(body, 0)];  // ReadUlog checked that 'D' has its msg_id.
    if (data.subscription == nullptr) return Status::Ok();
    data.layout = &log.layouts.find(data.subscription->topic)->second;
    data.data = body.substr(2);
    data.offset = static_cast<int64_t>(offset);
    return visit(data);
  };
  int64_t discarded = 0;
  for (const auto& [begin, end] : log.runs) {
    const Status status = WalkRun(bytes, begin, end, "", &discarded, on_message);
    if (!status.ok()) return status;
  }
  return Status::Ok();
}

}  // namespace ironfit
