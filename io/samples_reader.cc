#include "io/samples_reader.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <streambuf>

#include "common/utf8.h"
#include "io/csv_tokens.h"
#include "io/file_bytes.h"
#include "io/motioncal.h"
#include "io/ulog_samples.h"

namespace ironfit {
namespace {

// A stream that gives `prefix` and then the rest of `rest`: the bytes read to tell the format
// are handed on to the reader of that format, which reads the stream from its start. Written by
// hand because the standard library has no concatenating stream buffer.
class PrefixedStreambuf : public std::streambuf {
 public:
  PrefixedStreambuf(std::string prefix, std::istream& rest)
      : prefix_(std::move(prefix)), rest_(rest) {
    setg(prefix_.data(), prefix_.data(), prefix_.data() + prefix_.size());
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    rest_.read(buffer_, sizeof(buffer_));
    const std::streamsize got = rest_.gcount();
    if (got <= 0) return traits_type::eof();
    setg(buffer_, buffer_, buffer_ + got);
    return traits_type::to_int_type(*gptr());
  }

 private:
  std::string prefix_;
  std::istream& rest_;
  char buffer_[1 << 16];
};

// Up to `limit` bytes of the stream, fewer at its end.
std::string ReadUpTo(std::istream& in, std::size_t limit) {
  std::string head(limit, '\0');
  in.read(head.data(), static_cast<std::streamsize>(limit));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

// The whole of a text stream, stopped at a line longer than any samples file has (an endless
// stream such as /dev/zero ends there, and the reader's message for that line follows); a
// binary ULog stream is read to its end.
Status ReadStreamToEnd(std::istream& in, const std::string& shown, bool binary, std::string* all) {
  char buffer[1 << 16];
  std::size_t line_start = 0;
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    const std::size_t old_size = all->size();
    all->append(buffer, static_cast<std::size_t>(in.gcount()));
    if (binary) continue;
    const std::size_t newline = std::string_view(*all).substr(old_size).rfind('\n');
    if (newline != std::string_view::npos) line_start = old_size + newline + 1;
    if (all->size() - line_start > csv::kMaxLineBytes) break;
  }
  if (in.bad()) return Status::BadInput(shown + ": read error");
  return Status::Ok();
}

SamplesFormat FormatFor(const SamplesCsvOptions& options, std::string_view head) {
  return options.format == SamplesFormat::kAuto ? DetectSamplesFormat(head) : options.format;
}

// The CSV reader's message for a file read as CSV (--format=csv) that is MotionCal's stream,
// with a hint that says so: its header message alone would send the user looking for columns.
Status WithMotionCalHint(Status status, bool looks_like_motioncal) {
  if (status.code() != Status::Code::kBadInput || !looks_like_motioncal) return status;
  return Status::BadInput(status.message() +
                          " (this looks like MotionCal's serial stream of Raw: lines: "
                          "--format=motioncal or --format=auto reads it)");
}

}  // namespace

bool ParseSamplesFormat(const std::string& name, SamplesFormat* format) {
  for (SamplesFormat known : {SamplesFormat::kAuto, SamplesFormat::kCsv, SamplesFormat::kMotionCal,
                              SamplesFormat::kUlog}) {
    if (name == SamplesFormatName(known)) {
      *format = known;
      return true;
    }
  }
  return false;
}

const char* SamplesFormatName(SamplesFormat format) {
  switch (format) {
    case SamplesFormat::kAuto:
      return "auto";
    case SamplesFormat::kCsv:
      return "csv";
    case SamplesFormat::kMotionCal:
      return "motioncal";
    case SamplesFormat::kUlog:
      return "ulog";
  }
  return "auto";
}

SamplesFormat DetectSamplesFormat(std::string_view head) {
  if (LooksLikeUlog(head)) return SamplesFormat::kUlog;
  if (LooksLikeMotionCal(head)) return SamplesFormat::kMotionCal;
  return SamplesFormat::kCsv;
}

Status ReadSamplesBytes(std::string_view bytes, const std::string& source_name,
                        const SamplesCsvOptions& options, SampleTable* table) {
  switch (FormatFor(options, bytes.substr(0, kFormatProbeBytes))) {
    case SamplesFormat::kUlog:
      return ReadUlogSamples(bytes, source_name, options, table);
    case SamplesFormat::kMotionCal:
      return ReadMotionCalText(bytes, source_name, options, table);
    default:
      return WithMotionCalHint(ReadSamplesCsvText(bytes, source_name, options, table),
                               LooksLikeMotionCal(bytes.substr(0, kFormatProbeBytes)));
  }
}

Status ReadSamplesStream(std::istream& in, const std::string& source_name,
                         const SamplesCsvOptions& options, SampleTable* table) {
  std::string head = ReadUpTo(in, kFormatProbeBytes);
  if (in.bad()) return Status::BadInput(PrintableUtf8(source_name) + ": read error");
  const SamplesFormat format = FormatFor(options, head);
  if (format == SamplesFormat::kCsv) {
    // The CSV reader checks the header as soon as it has arrived (io/samples_csv.h).
    const bool looks_like_motioncal = LooksLikeMotionCal(head);
    PrefixedStreambuf buffer(std::move(head), in);
    std::istream joined(&buffer);
    return WithMotionCalHint(ReadSamplesCsv(joined, source_name, options, table),
                             looks_like_motioncal);
  }
  std::string all = std::move(head);
  const Status status =
      ReadStreamToEnd(in, PrintableUtf8(source_name), format == SamplesFormat::kUlog, &all);
  if (!status.ok()) return status;
  SamplesCsvOptions chosen = options;
  chosen.format = format;
  return ReadSamplesBytes(all, source_name, chosen, table);
}

Status ReadSamplesFile(const std::string& path, const SamplesCsvOptions& options,
                       SampleTable* table) {
  if (path == "-") return ReadSamplesStream(std::cin, "stdin", options, table);
  FileBytes bytes;
  bool is_regular = false;
  const Status status = ReadWholeFile(path, &bytes, &is_regular);
  if (!status.ok()) return status;
  if (is_regular) {
    const Status read = ReadSamplesBytes(bytes.view(), path, options, table);
    // A file changed under the reader makes any result of its bytes, a parse error too, moot.
    const Status unchanged = bytes.CheckUnchanged();
    return unchanged.ok() ? read : unchanged;
  }
  std::ifstream stream(path, std::ios::binary);
  if (!stream) {
    return Status::BadInput(PrintableUtf8(path) + ": cannot open: " + std::strerror(errno));
  }
  return ReadSamplesStream(stream, path, options, table);
}

// Declared with the CSV reader (io/samples_csv.h); here so that files are read one way.
Status ReadSamplesCsvFile(const std::string& path, const SamplesCsvOptions& options,
                          SampleTable* table) {
  SamplesCsvOptions csv = options;
  csv.format = SamplesFormat::kCsv;
  return ReadSamplesFile(path, csv, table);
}

}  // namespace ironfit
