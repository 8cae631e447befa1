// The one XML writer of the SVG plots and the HTML report: elements built as strings, with
// every text and attribute value escaped. Written by hand: the documents are small and built
// front to back, and Debian's XML libraries (libxml2, Xerces) would add a tree and a dependency
// to write what a few lines write.
#ifndef IRONFIT_REPORT_XML_WRITER_H_
#define IRONFIT_REPORT_XML_WRITER_H_

#include <string>
#include <string_view>

namespace ironfit {

// text with & < > " ' escaped for XML; bytes that are not well-formed UTF-8 (common/utf8.h),
// control characters and U+FFFE/U+FFFF (XML allows none of them) are each written as U+FFFD,
// visibly, so that any file name can go into a document and none goes in raw.
std::string XmlEscape(std::string_view text);

// One element: XmlElement("td").Attr("class", "sd").Text("1.5").Str() is
// <td class="sd">1.5</td>. An element given no content is written empty-tag (<rect .../>);
// one given empty text keeps its end tag (<th></th>), which HTML needs.
class XmlElement {
 public:
  explicit XmlElement(std::string_view name) : name_(name) {}

  XmlElement& Attr(std::string_view name, std::string_view value);
  XmlElement& Text(std::string_view text);
  XmlElement& Add(const XmlElement& child);
  // Markup that an XmlElement wrote (a plot, a row), or a constant of this program's.
  XmlElement& AddMarkup(std::string_view markup);

  std::string Str() const;

 private:
  std::string name_;
  std::string attributes_;
  std::string content_;
  bool has_content_ = false;
};

}  // namespace ironfit

#endif  // IRONFIT_REPORT_XML_WRITER_H_
