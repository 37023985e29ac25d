#include "pipeline/reports/junit.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "decoder/atomic_file.h"
#include "decoder/error.h"

namespace ae {

namespace fs = std::filesystem;

int JUnitSuite::failures() const {
  int n = 0;
  for (const JUnitCase& c : cases) n += c.failed;
  return n;
}

std::string XmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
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
        out += "&apos;";
        break;
      case '\t':
        out += "&#9;";
        break;
      case '\n':
        out += "&#10;";
        break;
      case '\r':
        out += "&#13;";
        break;
      default:
        out += (c < 0x20 || c == 0x7F) ? '?' : ch;
    }
  }
  return out;
}

std::string JUnitXml(const JUnitSuite& suite) {
  const std::string tests = std::to_string(suite.cases.size());
  const std::string failures = std::to_string(suite.failures());
  const std::string name = XmlEscape(suite.name);
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"" + name + "\" tests=\"" + tests + "\" failures=\"" + failures +
       "\" errors=\"0\">\n";
  x += "  <testsuite name=\"" + name + "\" tests=\"" + tests + "\" failures=\"" + failures +
       "\" errors=\"0\" skipped=\"0\">\n";
  for (const JUnitCase& c : suite.cases) {
    x += "    <testcase classname=\"" + XmlEscape(c.classname) + "\" name=\"" + XmlEscape(c.name) +
         "\"";
    if (!c.failed && c.system_out.empty()) {
      x += "/>\n";
      continue;
    }
    x += ">\n";
    if (c.failed) {
      x += "      <failure type=\"" + XmlEscape(c.failure_type) + "\" message=\"" +
           XmlEscape(c.failure_message) + "\">" + XmlEscape(c.failure_text) + "</failure>\n";
    }
    if (!c.system_out.empty())
      x += "      <system-out>" + XmlEscape(c.system_out) + "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

void WriteJUnit(const std::string& path, const JUnitSuite& suite) {
  WriteFileAtomic(path, JUnitXml(suite));
}

}  // namespace ae
