// Text files read whole (the calibration file, the truth file), and the check every text input
// gets before it is parsed: well-formed UTF-8 (common/utf8.h), so that what a reader accepts
// can be written back as it is.
#ifndef IRONFIT_IO_TEXT_FILE_H_
#define IRONFIT_IO_TEXT_FILE_H_

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "common/status.h"

namespace ironfit {

// The whole file; a kBadInput naming it when it cannot be opened or read.
Status ReadTextFile(const std::string& path, std::string* text);

// Ok when text is well-formed UTF-8; otherwise a kBadInput "source:line: ..." that shows the
// bytes that are not and says to save the file as UTF-8.
Status CheckUtf8Text(std::string_view text, const std::string& source);

// text, checked by CheckUtf8Text, parsed as JSON; otherwise "source: {what}not JSON (...)".
// nlohmann's parser also refuses a number beyond a double (1e400), which is no more usable.
Status ParseJsonText(const std::string& text, const std::string& source, const std::string& what,
                     nlohmann::json* document);

}  // namespace ironfit

#endif  // IRONFIT_IO_TEXT_FILE_H_
