// A minimal JUnit XML writer for CI systems (GitLab, Jenkins, GitHub
// annotations): one <testsuites> root holding one <testsuite> of <testcase>s.
//
// The XML is written by hand: no XML library is among our dependencies, and
// the subset needed (elements, attributes, text) is small. Every attribute
// value and text node goes through XmlEscape.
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

// Escapes & < > " ' as entities; tab, newline and carriage return as
// character references (so they survive in attribute values); other control
// characters, which XML 1.0 cannot carry at all, become '?'.
std::string XmlEscape(const std::string& text);

// The whole document, UTF-8, ending in a newline.
std::string JUnitXml(const JUnitSuite& suite);

// Writes JUnitXml(suite) atomically (temporary file in the same folder, then
// rename). Throws ae::Error(kIo) naming the path.
void WriteJUnit(const std::string& path, const JUnitSuite& suite);

}  // namespace ae
