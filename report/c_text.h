// Text made safe for a C header: literals, comments, and a template with @name@ holes.
#ifndef IRONFIT_REPORT_C_TEXT_H_
#define IRONFIT_REPORT_C_TEXT_H_

#include <Eigen/Core>
#include <map>
#include <string>
#include <string_view>

namespace ironfit {

// A C float constant that reads back as exactly static_cast<float>(value) (9 significant
// digits always round-trip a float); "0.0f" for a value that is not finite as a float.
std::string FloatLiteral(double value);

// "{x, y, z}" of FloatLiteral.
std::string FloatRow(const Eigen::Vector3d& v);

// True when static_cast<float>(value) is finite, for every coefficient of a matrix too.
bool FiniteAsFloat(double value);
bool FiniteAsFloat(const Eigen::MatrixXd& m);

// A C string literal holding `text` byte for byte.
std::string CStringLiteral(const std::string& text);

// Text from users (file names, IMU names, messages) fit for a /* */ comment: ASCII only, no
// comment delimiters, no trigraphs, no control characters.
std::string CommentText(std::string_view text);

// Joins words that a wrapped comment line must not separate; CommentText turns it into a space.
inline constexpr char kCommentGlue = '\x1F';

// `text` as " * " comment lines wrapped at 96 columns, the first after `lead` and the others
// indented by `indent` spaces; each line ends with "\n".
std::string WrappedComment(const std::string& lead, const std::string& text, std::size_t indent);

// `pattern` with every "@name@" replaced by values.at(name), in one pass (values are not
// scanned again, so a file name holding '@' stays as it is). A hole without a value is a
// mistake of the caller's template: it is left as it is, so that the C compiler refuses it.
std::string FillTemplate(const std::string& pattern,
                         const std::map<std::string, std::string>& values);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_C_TEXT_H_
