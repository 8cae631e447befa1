#include "io/text_file.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/count_newlines.h"
#include "common/utf8.h"

namespace ironfit {

Status ReadTextFile(const std::string& path, std::string* text) {
  const std::string shown = PrintableUtf8(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::BadInput(shown + ": cannot open: " + std::strerror(errno));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) return Status::BadInput(shown + ": cannot read: " + std::strerror(errno));
  *text = std::move(contents).str();
  return Status::Ok();
}

Status CheckUtf8Text(std::string_view text, const std::string& source) {
  const std::size_t bad = FirstInvalidUtf8(text);
  if (bad == text.size()) return Status::Ok();
  const std::size_t line_start =
      text.rfind('\n', bad) == std::string_view::npos ? 0 : text.rfind('\n', bad) + 1;
  const int64_t line = 1 + static_cast<int64_t>(CountNewlines(text.substr(0, line_start)));
  // A little of what comes before, so that the bytes can be found in the line.
  const std::size_t from = std::max(line_start, bad >= 16 ? bad - 16 : 0);
  const std::size_t line_end = std::min(text.find('\n', bad), text.size());
  return Status::BadInput(PrintableUtf8(source) + ":" + std::to_string(line) +
                          ": bytes that are not UTF-8 text (Latin-1?) in " +
                          QuoteForMessage(text.substr(from, line_end - from), 32) +
                          ": save the file as UTF-8");
}

Status ParseJsonText(const std::string& text, const std::string& source, const std::string& what,
                     nlohmann::json* document) {
  const Status status = CheckUtf8Text(text, source);
  if (!status.ok()) return status;
  try {
    *document = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& error) {
    // The parser's message quotes what it read, which may end in the middle of a character.
    return Status::BadInput(source + ": " + what + "not JSON (" + PrintableUtf8(error.what(), 300) +
                            ")");
  }
  return Status::Ok();
}

}  // namespace ironfit
