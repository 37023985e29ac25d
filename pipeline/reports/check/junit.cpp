#include "pipeline/reports/check/junit.h"

#include <libxml/xmlwriter.h>

#include <memory>

#include "decoder/atomic_file.h"
#include "decoder/error.h"

namespace ae {
namespace {

// Length of the UTF-8 sequence starting at s[i], or 0 when it is not one.
size_t Utf8Length(const std::string& s, size_t i) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return 0;
  return n;
}

class Writer {
 public:
  Writer()
      : buffer_(xmlBufferCreate()), w_(buffer_ ? xmlNewTextWriterMemory(buffer_, 0) : nullptr) {
    if (!w_) throw InternalError("JUnit XML: libxml2 could not make a writer");
    xmlTextWriterSetIndent(w_, 1);
    xmlTextWriterSetIndentString(w_, reinterpret_cast<const xmlChar*>("  "));
  }
  ~Writer() {
    if (w_) xmlFreeTextWriter(w_);
    if (buffer_) xmlBufferFree(buffer_);
  }
  void Start(const char* element) { Ok(xmlTextWriterStartElement(w_, X(element))); }
  void End() { Ok(xmlTextWriterEndElement(w_)); }
  void Attribute(const char* name, const std::string& value) {
    Ok(xmlTextWriterWriteAttribute(w_, X(name), X(XmlSafeText(value).c_str())));
  }
  void Text(const std::string& text) {
    Ok(xmlTextWriterWriteString(w_, X(XmlSafeText(text).c_str())));
  }
  void Begin() { Ok(xmlTextWriterStartDocument(w_, nullptr, "UTF-8", nullptr)); }
  std::string Finish() {
    Ok(xmlTextWriterEndDocument(w_));
    xmlFreeTextWriter(w_);  // flushes into the buffer
    w_ = nullptr;
    return std::string(reinterpret_cast<const char*>(xmlBufferContent(buffer_)),
                       static_cast<size_t>(xmlBufferLength(buffer_)));
  }

 private:
  static const xmlChar* X(const char* s) { return reinterpret_cast<const xmlChar*>(s); }
  static void Ok(int rc) {
    if (rc < 0) throw InternalError("JUnit XML: libxml2 xmlTextWriter failed");
  }
  xmlBufferPtr buffer_;
  xmlTextWriterPtr w_;
};

}  // namespace

int JUnitSuite::failures() const {
  int n = 0;
  for (const JUnitCase& c : cases) n += c.failed;
  return n;
}

std::string XmlSafeText(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    const size_t n = Utf8Length(text, i);
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (n == 0) {
      out += '?';
      ++i;
      continue;
    }
    if (n == 1 && ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F))
      out += '?';
    else
      out.append(text, i, n);
    i += n;
  }
  return out;
}

std::string JUnitXml(const std::vector<JUnitSuite>& suites) {
  int tests = 0, failures = 0;
  for (const JUnitSuite& s : suites) {
    tests += static_cast<int>(s.cases.size());
    failures += s.failures();
  }
  Writer w;
  w.Begin();
  w.Start("testsuites");
  w.Attribute("name", suites.size() == 1 ? suites[0].name : std::string("avatar-eval check"));
  w.Attribute("tests", std::to_string(tests));
  w.Attribute("failures", std::to_string(failures));
  w.Attribute("errors", "0");
  for (const JUnitSuite& s : suites) {
    w.Start("testsuite");
    w.Attribute("name", s.name);
    w.Attribute("tests", std::to_string(s.cases.size()));
    w.Attribute("failures", std::to_string(s.failures()));
    w.Attribute("errors", "0");
    w.Attribute("skipped", "0");
    for (const JUnitCase& c : s.cases) {
      w.Start("testcase");
      w.Attribute("classname", c.classname);
      w.Attribute("name", c.name);
      if (c.failed) {
        w.Start("failure");
        w.Attribute("type", c.failure_type);
        w.Attribute("message", c.failure_message);
        w.Text(c.failure_text);
        w.End();
      }
      if (!c.system_out.empty()) {
        w.Start("system-out");
        w.Text(c.system_out);
        w.End();
      }
      w.End();
    }
    w.End();
  }
  w.End();
  return w.Finish();
}

std::string JUnitXml(const JUnitSuite& suite) { return JUnitXml(std::vector<JUnitSuite>{suite}); }

void WriteJUnit(const std::string& path, const std::vector<JUnitSuite>& suites) {
  WriteFileAtomic(path, JUnitXml(suites));
}

}  // namespace ae
