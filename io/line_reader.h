// Splits a stream into lines without a copy per line.
//
// std::getline allocates and copies each line; reading a million rows that way costs more than
// parsing them, so the stream is read in large blocks and lines are handed out as views into
// the block. A line longer than max_line_bytes is reported instead of buffered without bound.
#ifndef IRONFIT_IO_LINE_READER_H_
#define IRONFIT_IO_LINE_READER_H_

#include <cstddef>
#include <cstdint>
#include <istream>
#include <string_view>
#include <vector>

namespace ironfit {

class LineReader {
 public:
  enum class Result { kLine, kEnd, kTooLong, kReadError };

  explicit LineReader(std::istream& in, std::size_t max_line_bytes = 65536);

  // The next line without its "\n" or "\r\n"; valid until the next call. line_number() is the
  // 1-based number of that line (also for kTooLong).
  Result Next(std::string_view* line);
  int64_t line_number() const { return line_number_; }

 private:
  // Reads more of the stream after the unconsumed part; false at the end of the stream.
  bool Fill();

  std::istream& in_;
  std::size_t max_line_bytes_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;  // First unconsumed byte.
  std::size_t end_ = 0;    // One past the last valid byte.
  bool at_eof_ = false;
  int64_t line_number_ = 0;
};

}  // namespace ironfit

#endif  // IRONFIT_IO_LINE_READER_H_
