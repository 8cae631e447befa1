#include "report/xml_writer.h"

#include "common/utf8.h"

namespace ironfit {
namespace {

constexpr char kReplacement[] = "\xEF\xBF\xBD";  // U+FFFD.

// U+FFFE and U+FFFF, well-formed UTF-8 but not XML characters.
bool IsXmlNonCharacter(std::string_view text, std::size_t i) {
  return text.compare(i, 3, "\xEF\xBF\xBE") == 0 || text.compare(i, 3, "\xEF\xBF\xBF") == 0;
}

}  // namespace

std::string XmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t length = Utf8SequenceLength(text, i);
    if (length == 0 || (length == 3 && IsXmlNonCharacter(text, i))) {
      out += kReplacement;
      i += length == 0 ? 1 : length;
      continue;
    }
    if (length > 1) {
      out.append(text, i, length);
      i += length;
      continue;
    }
    const char c = text[i++];
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += kReplacement;
        } else {
          out += c;
        }
    }
  }
  return out;
}

XmlElement& XmlElement::Attr(std::string_view name, std::string_view value) {
  attributes_ += " ";
  attributes_ += name;
  attributes_ += "=\"" + XmlEscape(value) + "\"";
  return *this;
}

XmlElement& XmlElement::Text(std::string_view text) {
  has_content_ = true;
  content_ += XmlEscape(text);
  return *this;
}

XmlElement& XmlElement::Add(const XmlElement& child) { return AddMarkup(child.Str()); }

XmlElement& XmlElement::AddMarkup(std::string_view markup) {
  has_content_ = true;
  content_ += markup;
  return *this;
}

std::string XmlElement::Str() const {
  if (!has_content_) return "<" + name_ + attributes_ + "/>";
  return "<" + name_ + attributes_ + ">" + content_ + "</" + name_ + ">";
}

}  // namespace ironfit
