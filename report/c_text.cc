#include "report/c_text.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ironfit {
namespace {

// Comment lines are wrapped here so that the header reads well beside the firmware's code.
constexpr std::size_t kCommentColumns = 96;

// The bytes CommentText copies as they are: printable ASCII other than the three that start a
// sequence it breaks.
bool IsPlainCommentByte(unsigned char c) {
  return c >= 0x20 && c < 0x7F && c != '*' && c != '/' && c != '?';
}

// White space as the C locale's isspace has it.
bool IsCSpace(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

}  // namespace

bool FiniteAsFloat(double value) { return std::isfinite(static_cast<float>(value)); }

bool FiniteAsFloat(const Eigen::MatrixXd& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (!FiniteAsFloat(m.data()[i])) return false;
  }
  return true;
}

// "5" needs a point before the suffix ("5f" is not C); a non-finite value never becomes "inff".
std::string FloatLiteral(double value) {
  const float f = static_cast<float>(value);
  if (!std::isfinite(f)) return "0.0f";
  std::string text = fmt::format("{:.9g}", static_cast<double>(f));
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text + "f";
}

std::string FloatRow(const Eigen::Vector3d& v) {
  return "{" + FloatLiteral(v[0]) + ", " + FloatLiteral(v[1]) + ", " + FloatLiteral(v[2]) + "}";
}

// Octal escapes take at most three digits, so unlike \x they cannot swallow the characters
// that follow; '?' is escaped against trigraphs.
std::string CStringLiteral(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\' || c == '?') {
      out += '\\';
      out += ch;
    } else if (c >= 0x20 && c < 0x7F) {
      out += ch;
    } else {
      out += fmt::format("\\{:03o}", c);
    }
  }
  return out + "\"";
}

// ASCII only, because some embedded toolchains reject other bytes; no "*/" or "/*" (the first
// ends the comment, the second is an error under -Wall -Werror), no "??" (C99 trigraphs, "??/"
// is a backslash) and no control characters (a newline would leave the comment's layout).
std::string CommentText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    // A run of plain bytes in one append: most text is all of them.
    const std::size_t plain_start = i;
    while (i < text.size() && IsPlainCommentByte(static_cast<unsigned char>(text[i]))) ++i;
    out.append(text, plain_start, i - plain_start);
    if (i == text.size()) break;
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const unsigned char next = i + 1 < text.size() ? static_cast<unsigned char>(text[i + 1]) : 0;
    // The lead byte first: a comparison per byte with each sequence was most of a header's time.
    if (c == 0xC2 && next == 0xB5) {  // µ
      out += 'u';
      ++i;
    } else if (c == 0xC3 && next == 0x97) {  // ×
      out += 'x';
      ++i;
    } else if (c == 0xC2 && next == 0xB1) {  // ± (the registry's ranges)
      out += "+/-";
      ++i;
    } else if (c < 0x20 || c == 0x7F) {
      out += ' ';
    } else if (c >= 0x80) {
      out += '_';
    } else if ((c == '*' && next == '/') || (c == '/' && next == '*') ||
               (c == '?' && next == '?')) {
      out += static_cast<char>(c);
      out += ' ';
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string WrappedComment(const std::string& lead, const std::string& text, std::size_t indent) {
  std::string out;
  std::string line = " * " + CommentText(lead);
  const std::size_t line_start = line.size();
  bool first = true;
  // Words split at the C locale's white space, as `istringstream >> word` splits them, by a scan:
  // a stream per comment was most of a firmware header's formatting, and then find_first_of's
  // call of memchr for every byte the most of what was left.
  const std::string_view all(text);
  std::size_t begin = 0;
  for (;;) {
    while (begin < all.size() && IsCSpace(all[begin])) ++begin;
    if (begin == all.size()) break;
    std::size_t end = begin;
    while (end < all.size() && !IsCSpace(all[end])) ++end;
    const std::string word = CommentText(all.substr(begin, end - begin));
    begin = end;
    const bool line_empty = line.size() == line_start;
    if (!line_empty && line.size() + 1 + word.size() > kCommentColumns) {
      out += line;
      out += '\n';
      line = " * " + std::string(indent, ' ');
      first = true;
    }
    if (!first) line += ' ';
    line += word;
    first = false;
  }
  out += line;
  out += '\n';
  return out;
}

// Written here rather than with fmt: C code is full of braces, which fmt's templates would
// need doubled, and the template is there to be read as the C it becomes.
std::string FillTemplate(const std::string& pattern,
                         const std::map<std::string, std::string>& values) {
  std::string out;
  std::size_t at = 0;
  while (at < pattern.size()) {
    const std::size_t open = pattern.find('@', at);
    const std::size_t close = open == std::string::npos ? open : pattern.find('@', open + 1);
    if (close == std::string::npos) break;
    out.append(pattern, at, open - at);
    const auto value = values.find(pattern.substr(open + 1, close - open - 1));
    if (value == values.end()) {
      out += '@';  // Not a hole: the second '@' may open the next one.
      at = open + 1;
      continue;
    }
    out += value->second;
    at = close + 1;
  }
  return out.append(pattern, at, std::string::npos);
}

}  // namespace ironfit
