#include "decoder/ply_reader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "decoder/error.h"
#include "decoder/input_limits.h"

namespace ae {
namespace {

// A value read from the file, for messages: whole numbers without a point.
std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

enum class Encoding { kAscii, kLittle, kBig };

struct Property {
  std::string name;
  std::string type;        // scalar type, or the item type of a list
  std::string count_type;  // list count type; empty = scalar
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
};

// Byte size of a PLY scalar type (both spellings of the specification), 0
// for an unknown one.
int TypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

bool IsFloatType(const std::string& t) {
  return t == "float" || t == "float32" || t == "double" || t == "float64";
}

// The body after the header, read element by element.
class Body {
 public:
  Body(const std::string& path, const std::string& data, size_t pos, Encoding enc)
      : path_(path), data_(data), pos_(pos), enc_(enc) {}

  // One value of scalar type `type`; `where` names the element, row and
  // property for the truncation message.
  double Read(const std::string& type, const std::string& where) {
    if (enc_ == Encoding::kAscii) return ReadAscii(type, where);
    const int n = TypeSize(type);
    if (pos_ + n > data_.size())
      throw InputError(path_ + ": " + where + ": file truncated (binary body ends at byte " +
                       std::to_string(data_.size()) + ")");
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (enc_ == Encoding::kBig) {
      for (int i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    }
    if (type == "char" || type == "int8") return static_cast<int8_t>(b[0]);
    if (type == "uchar" || type == "uint8") return b[0];
    if (n == 2) {
      uint16_t u;
      std::memcpy(&u, b, 2);
      return (type == "short" || type == "int16") ? static_cast<double>(static_cast<int16_t>(u))
                                                  : static_cast<double>(u);
    }
    if (type == "float" || type == "float32") {
      float f;
      std::memcpy(&f, b, 4);
      return f;
    }
    if (n == 4) {
      uint32_t u;
      std::memcpy(&u, b, 4);
      return (type == "int" || type == "int32") ? static_cast<double>(static_cast<int32_t>(u))
                                                : static_cast<double>(u);
    }
    double d;
    std::memcpy(&d, b, 8);
    return d;
  }

 private:
  double ReadAscii(const std::string& type, const std::string& where) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= data_.size()) throw InputError(path_ + ": " + where + ": file truncated");
    size_t end = pos_;
    while (end < data_.size() && !std::isspace(static_cast<unsigned char>(data_[end]))) ++end;
    const std::string token = data_.substr(pos_, end - pos_);
    pos_ = end;
    char* stop = nullptr;
    const double v = std::strtod(token.c_str(), &stop);
    if (*stop != '\0' || token.empty())
      throw InputError(path_ + ": " + where + ": '" + token + "' is not a number");
    if (!IsFloatType(type) && v != std::floor(v))
      throw InputError(path_ + ": " + where + ": '" + token + "' is not an integer (" + type + ")");
    return v;
  }

  const std::string& path_;
  const std::string& data_;
  size_t pos_;
  Encoding enc_;
};

}  // namespace

PolygonMesh ReadPlyMesh(const std::string& path) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  // Header: lines up to and including "end_header".
  size_t pos = 0;
  int line_no = 0;
  auto next_line = [&](std::string* line) {
    if (pos >= data.size()) return false;
    size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) nl = data.size();
    *line = data.substr(pos, nl - pos);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    pos = nl + 1;
    ++line_no;
    return true;
  };
  std::string line;
  if (!next_line(&line) || line != "ply")
    throw InputError(path + ": line 1: expected 'ply', the PLY magic");
  Encoding enc = Encoding::kAscii;
  bool have_format = false, ended = false;
  std::vector<Element> elements;
  while (next_line(&line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    const std::string where = path + ": header line " + std::to_string(line_no);
    if (word.empty() || word == "comment" || word == "obj_info") continue;
    if (word == "end_header") {
      ended = true;
      break;
    }
    if (word == "format") {
      std::string f, version;
      ls >> f >> version;
      if (f == "ascii")
        enc = Encoding::kAscii;
      else if (f == "binary_little_endian")
        enc = Encoding::kLittle;
      else if (f == "binary_big_endian")
        enc = Encoding::kBig;
      else
        throw InputError(where + ": format '" + f +
                         "': expected ascii, binary_little_endian or binary_big_endian");
      if (version != "1.0")
        throw InputError(where + ": format version '" + version + "': expected 1.0");
      have_format = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (e.name.empty() || count < 0 || ls.fail())
        throw InputError(where + ": '" + line + "': expected 'element NAME COUNT'");
      e.count = static_cast<size_t>(count);
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw InputError(where + ": property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        ls >> p.count_type >> p.type >> p.name;
        if (TypeSize(p.count_type) == 0 || IsFloatType(p.count_type))
          throw InputError(where + ": list count type '" + p.count_type +
                           "': expected an integer type");
      } else {
        p.type = t;
        ls >> p.name;
      }
      if (TypeSize(p.type) == 0)
        throw InputError(where + ": property type '" + p.type + "': not a PLY type");
      if (p.name.empty()) throw InputError(where + ": property without a name");
      elements.back().properties.push_back(p);
    } else {
      throw InputError(where + ": unknown header keyword '" + word + "'");
    }
  }
  if (!ended) throw InputError(path + ": header has no end_header line (truncated?)");
  if (!have_format) throw InputError(path + ": header has no format line");

  PolygonMesh m;
  bool have_vertex = false;
  Body body(path, data, pos, enc);
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    // Every value of a row takes at least one byte (binary) or character
    // (ASCII): a count the rest of the file cannot hold is refused before
    // anything that size is allocated.
    const size_t rest = data.size() - std::min(data.size(), pos);
    if (e.count > rest / std::max<size_t>(1, e.properties.size()))
      throw InputError(path + ": element " + e.name + " " + std::to_string(e.count) + ": " +
                       std::to_string(e.properties.size()) + " values per row, and the file has " +
                       std::to_string(rest) + " bytes after its header");
    int xyz[3] = {-1, -1, -1};
    int indices = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (is_vertex && p.count_type.empty()) {
        if (p.name == "x") xyz[0] = static_cast<int>(k);
        if (p.name == "y") xyz[1] = static_cast<int>(k);
        if (p.name == "z") xyz[2] = static_cast<int>(k);
      }
      if (is_face && !p.count_type.empty() &&
          (p.name == "vertex_indices" || p.name == "vertex_index"))
        indices = static_cast<int>(k);
    }
    if (is_vertex) {
      for (int a = 0; a < 3; ++a)
        if (xyz[a] < 0)
          throw InputError(path + ": element vertex: no scalar property '" +
                           std::string(1, "xyz"[a]) + "'");
      have_vertex = true;
      m.positions.assign(e.count * 3, 0.0);
    }
    if (is_face && indices < 0)
      throw InputError(path + ": element face: no list property 'vertex_indices'");
    for (size_t row = 0; row < e.count; ++row) {
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        const std::string where =
            "element " + e.name + " row " + std::to_string(row) + ", property " + p.name;
        if (p.count_type.empty()) {
          const double v = body.Read(p.type, where);
          for (int a = 0; a < 3; ++a) {
            if (!is_vertex || static_cast<int>(k) != xyz[a]) continue;
            if (!std::isfinite(v))
              throw InputError(path + ": " + where + ": value " + std::to_string(v) +
                               " is not finite");
            m.positions[row * 3 + a] = v;
          }
          continue;
        }
        const double n = body.Read(p.count_type, where + " (count)");
        // An ASCII count may be any number: only a whole one that the rest
        // of the file can hold (an item takes at least one byte) is a count.
        if (!(n >= 0 && n <= static_cast<double>(data.size()) && n == std::floor(n)))
          throw InputError(path + ": " + where + ": list count " + Number(n) +
                           ": expected a whole number of items the file can hold");
        const bool keep = is_face && static_cast<int>(k) == indices;
        if (keep && n < 3)
          throw InputError(path + ": " + where + ": a face of " + std::to_string(n) +
                           " vertices (at least 3 needed)");
        for (size_t j = 0; j < static_cast<size_t>(n); ++j) {
          const double v = body.Read(p.type, where + "[" + std::to_string(j) + "]");
          if (!keep) continue;
          // Written so that NaN fails too; 2.5 is no vertex index either.
          if (!have_vertex || !(v >= 0 && v < static_cast<double>(m.vertex_count())) ||
              v != std::floor(v))
            throw InputError(path + ": " + where + "[" + std::to_string(j) + "]: vertex index " +
                             Number(v) + " outside [0, " + std::to_string(m.vertex_count()) +
                             ") or not whole");
          m.face_vertices.push_back(static_cast<uint32_t>(v));
        }
        if (keep) m.face_start.push_back(static_cast<uint32_t>(m.face_vertices.size()));
      }
    }
  }
  if (!have_vertex) throw InputError(path + ": no element 'vertex'");
  return m;
}

}  // namespace ae
