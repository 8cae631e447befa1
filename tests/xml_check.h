// xmllint's verdict on a document, for the tests of the SVG and HTML outputs.
#ifndef IRONFIT_TESTS_XML_CHECK_H_
#define IRONFIT_TESTS_XML_CHECK_H_

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace ironfit {

inline bool HaveXmllint() { return std::system("command -v xmllint > /dev/null 2>&1") == 0; }

// Whether text is well-formed XML; on failure the message holds xmllint's first complaint.
// name must be unique within the test binary (it names the temporary file).
inline ::testing::AssertionResult WellFormedXml(const std::string& text, const std::string& name) {
  const std::string path = ::testing::TempDir() + "/xml_check_" + name + ".xml";
  {
    std::ofstream out(path);
    out << text;
  }
  const std::string log = path + ".log";
  const int status = std::system(("xmllint --noout '" + path + "' 2> '" + log + "'").c_str());
  std::ifstream messages(log);
  std::string first_line;
  std::getline(messages, first_line);
  std::filesystem::remove(log);
  if (status != 0) return ::testing::AssertionFailure() << name << ": " << first_line;
  std::filesystem::remove(path);
  return ::testing::AssertionSuccess();
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_XML_CHECK_H_
