// JUnit XML for CI systems (GitLab's junit report, Jenkins, GitHub test
// reporters): one <testsuites> root holding a <testsuite> of <testcase>s per
// JUnitSuite. Written with libxml2's xmlTextWriter, which escapes markup in
// attributes and text (newlines and tabs in attributes as character
// references, so they survive).
#pragma once

#include <string>
#include <vector>

namespace ae {

struct JUnitCase {
  std::string classname;
  std::string name;
  bool failed = false;
  std::string failure_type;     // the <failure type="..."> attribute
  std::string failure_message;  // the <failure message="..."> attribute
  std::string failure_text;     // the <failure> element's text
  std::string system_out;       // a <system-out> note when not empty
};

struct JUnitSuite {
  std::string name;
  std::vector<JUnitCase> cases;
  int failures() const;
};

// What XML 1.0 can carry of `text`: control characters other than tab,
// newline and carriage return, and bytes that are not UTF-8, become '?'.
std::string XmlSafeText(const std::string& text);

// The whole document, UTF-8, ending in a newline. Throws ae::Error(kInternal)
// if libxml2 fails.
std::string JUnitXml(const std::vector<JUnitSuite>& suites);
std::string JUnitXml(const JUnitSuite& suite);

// Writes JUnitXml(suites) atomically (temporary file in the same folder, then
// rename). Throws ae::Error(kIo) naming the path.
void WriteJUnit(const std::string& path, const std::vector<JUnitSuite>& suites);

}  // namespace ae
