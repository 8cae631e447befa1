#include "report/svg_draw.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "report/xml_writer.h"

namespace ironfit::svg {
namespace {

constexpr char kFont[] =
    "system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, sans-serif";

XmlElement With(const char* name, const Attributes& attributes) {
  XmlElement element(name);
  for (const auto& [key, value] : attributes) element.Attr(key, value);
  return element;
}

}  // namespace

std::string Coord(double value) { return fmt::format("{:.1f}", value); }

std::string Label(double value, int decimals) {
  std::string text = fmt::format("{:.{}f}", value, decimals);
  if (text[0] == '-') {
    const bool zero = text.find_first_not_of("-0.") == std::string::npos;
    text = zero ? text.substr(1) : kMinus + text.substr(1);
  }
  return text;
}

double NiceCeil(double value) {
  const double power = std::pow(10.0, std::floor(std::log10(value)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= value * (1.0 - 1e-12)) return m * power;
  }
  return 10.0 * power;
}

int DecimalsFor(double step) {
  const int decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return std::min(std::max(decimals, 0), 6);
}

std::vector<double> Ticks(double low, double high, double step) {
  std::vector<double> ticks;
  for (double k = std::ceil(low / step - 1e-9); k * step <= high + 1e-9 * step; k += 1.0) {
    ticks.push_back(k * step);
  }
  return ticks;
}

std::vector<std::string> Wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    start = end + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

std::string Open(double width, double height) {
  const std::string open = With("svg", {{"xmlns", "http://www.w3.org/2000/svg"},
                                        {"version", "1.1"},
                                        {"width", Coord(width)},
                                        {"height", Coord(height)},
                                        {"viewBox", "0 0 " + Coord(width) + " " + Coord(height)},
                                        {"font-family", kFont},
                                        {"font-size", "12"},
                                        {"fill", kInk}})
                               .Text("")
                               .Str();
  // The start tag alone: the plots append their elements and the end tag.
  return open.substr(0, open.size() - std::string("</svg>").size()) + "\n" +
         With("rect", {{"width", "100%"}, {"height", "100%"}, {"fill", "#ffffff"}}).Str() + "\n";
}

std::string Text(double x, double y, const std::string& text, const Attributes& attributes) {
  Attributes all = {{"x", Coord(x)}, {"y", Coord(y)}};
  all.insert(all.end(), attributes.begin(), attributes.end());
  return With("text", all).Text(text).Str() + "\n";
}

std::string Line(double x1, double y1, double x2, double y2, const std::string& stroke,
                 double width) {
  return With("line", {{"x1", Coord(x1)},
                       {"y1", Coord(y1)},
                       {"x2", Coord(x2)},
                       {"y2", Coord(y2)},
                       {"stroke", stroke},
                       {"stroke-width", Coord(width)}})
             .Str() +
         "\n";
}

std::string Dot(double x, double y, const std::string& colour, double diameter) {
  return With("circle",
              {{"cx", Coord(x)}, {"cy", Coord(y)}, {"r", Coord(diameter / 2)}, {"fill", colour}})
             .Str() +
         "\n";
}

std::string Rect(double x, double y, double w, double h, const Attributes& attributes) {
  Attributes all = {{"x", Coord(x)}, {"y", Coord(y)}, {"width", Coord(w)}, {"height", Coord(h)}};
  all.insert(all.end(), attributes.begin(), attributes.end());
  return With("rect", all).Str() + "\n";
}

std::string Titles(double width, const std::string& title, const std::string& subtitle) {
  std::string out = Text(width / 2, 24, title,
                         {{"text-anchor", "middle"}, {"font-size", "16"}, {"font-weight", "600"}});
  if (!subtitle.empty()) {
    out += Text(width / 2, 44, subtitle, {{"text-anchor", "middle"}, {"fill", kMuted}});
  }
  return out;
}

Attributes Turned(double degrees, double x, double y) {
  return {{"text-anchor", "middle"},
          {"transform",
           "rotate(" + fmt::format("{:.0f}", degrees) + " " + Coord(x) + " " + Coord(y) + ")"}};
}

}  // namespace ironfit::svg
