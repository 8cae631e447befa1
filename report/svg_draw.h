// What the SVG plots draw with: numbers for axes and people, and the few elements they use,
// written through the one XML writer (report/xml_writer.h).
#ifndef IRONFIT_REPORT_SVG_DRAW_H_
#define IRONFIT_REPORT_SVG_DRAW_H_

#include <string>
#include <utility>
#include <vector>

namespace ironfit::svg {

inline constexpr char kInk[] = "#1f2933";
inline constexpr char kMuted[] = "#616e7c";
inline constexpr char kGrid[] = "#e4e7eb";
inline constexpr char kFrame[] = "#9aa5b1";
inline constexpr char kMinus[] = "\xE2\x88\x92";  // U+2212: a minus sign as wide as the plus.

// Attribute names and values, in order.
using Attributes = std::vector<std::pair<std::string, std::string>>;

// SVG coordinates: one decimal is a tenth of a pixel, finer than any screen shows.
std::string Coord(double value);

// A number for people: the typographic minus, and no "-0".
std::string Label(double value, int decimals);

// 1, 2 or 5 times a power of ten, at least value (> 0).
double NiceCeil(double value);

// Decimals that show a multiple of step exactly (up to 6).
int DecimalsFor(double step);

// Ticks at multiples of step within [low, high].
std::vector<double> Ticks(double low, double high, double step);

// Words on lines of at most width characters.
std::vector<std::string> Wrap(const std::string& text, std::size_t width);

// The document's start tag and white background; the document ends with "</svg>\n".
std::string Open(double width, double height);

// Each element on a line of its own.
std::string Text(double x, double y, const std::string& text, const Attributes& attributes = {});
std::string Line(double x1, double y1, double x2, double y2, const std::string& stroke,
                 double width = 1.0);
std::string Dot(double x, double y, const std::string& colour, double diameter);
std::string Rect(double x, double y, double w, double h, const Attributes& attributes);

// The title (bold, centred) and the subtitle below it (empty: none).
std::string Titles(double width, const std::string& title, const std::string& subtitle);

// Attributes that centre a text and turn it by `degrees` about (x, y): a vertical axis label.
Attributes Turned(double degrees, double x, double y);

}  // namespace ironfit::svg

#endif  // IRONFIT_REPORT_SVG_DRAW_H_
