#include "io/line_reader.h"

#include <algorithm>
#include <cstring>

namespace ironfit {

LineReader::LineReader(std::istream& in, std::size_t max_line_bytes)
    : in_(in),
      max_line_bytes_(max_line_bytes),
      buffer_(std::max<std::size_t>(1 << 20, 2 * max_line_bytes + 2)) {}

bool LineReader::Fill() {
  if (at_eof_) return false;
  if (begin_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  in_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
  const std::streamsize got = in_.gcount();
  end_ += static_cast<std::size_t>(got);
  if (!in_) at_eof_ = true;
  return got > 0;
}

LineReader::Result LineReader::Next(std::string_view* line) {
  std::size_t searched = begin_;
  for (;;) {
    const char* start = buffer_.data() + begin_;
    const char* newline =
        static_cast<const char*>(std::memchr(buffer_.data() + searched, '\n', end_ - searched));
    if (newline != nullptr) {
      std::size_t length = static_cast<std::size_t>(newline - start);
      ++line_number_;
      begin_ += length + 1;
      if (length > max_line_bytes_) return Result::kTooLong;
      if (length > 0 && start[length - 1] == '\r') --length;
      *line = std::string_view(start, length);
      return Result::kLine;
    }
    if (end_ - begin_ > max_line_bytes_) {
      // Skip the rest of this line so that the caller may go on, and report it.
      ++line_number_;
      for (;;) {
        begin_ = end_;
        if (!Fill()) return Result::kTooLong;
        const char* nl = static_cast<const char*>(std::memchr(buffer_.data(), '\n', end_));
        if (nl != nullptr) {
          begin_ = static_cast<std::size_t>(nl - buffer_.data()) + 1;
          return Result::kTooLong;
        }
      }
    }
    searched = end_ - begin_;
    if (!Fill()) {
      if (in_.bad()) return Result::kReadError;
      if (end_ == begin_) return Result::kEnd;
      // The last line has no newline.
      std::size_t length = end_ - begin_;
      const char* last = buffer_.data() + begin_;
      ++line_number_;
      begin_ = end_;
      if (length > 0 && last[length - 1] == '\r') --length;
      *line = std::string_view(last, length);
      return Result::kLine;
    }
    searched += begin_;  // Fill() moved the unconsumed part to the front.
  }
}

}  // namespace ironfit
