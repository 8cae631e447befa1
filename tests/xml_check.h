// xmllint's verdict on a document, for the tests of the SVG and HTML outputs.
#ifndef IRONFIT_TESTS_XML_CHECK_H_
#define IRONFIT_TESTS_XML_CHECK_H_

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/testing.h"

namespace ironfit {

// Whether text is well-formed XML; on failure the message holds xmllint's first complaint.
// name must be unique within the test (it names the temporary file).
inline ::testing::AssertionResult WellFormedXml(const std::string& text, const std::string& name) {
  const std::string path = TempPath("xml_check_" + name + ".xml");
  WriteFile(path, text);
  const std::string log = path + ".log";
  const int status = RunShell("xmllint --noout '" + path + "' 2> '" + log + "'");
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
