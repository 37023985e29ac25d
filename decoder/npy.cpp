#include "decoder/npy.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <sstream>

#include "decoder/error.h"
#include "decoder/input_limits.h"

namespace ae {
namespace {

std::string ShapeString(const std::vector<size_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

// Minimal parser for the Python dict literal of an .npy header, e.g.
// {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
class HeaderParser {
 public:
  HeaderParser(const std::string& path, const std::string& text) : path_(path), s_(text) {}

  void Parse(std::string* descr, bool* fortran, std::vector<size_t>* shape) {
    bool have_descr = false, have_fortran = false, have_shape = false;
    Skip();
    Expect('{');
    while (true) {
      Skip();
      if (Peek() == '}') break;
      std::string key = ParseString("header key");
      Skip();
      Expect(':');
      Skip();
      if (key == "descr") {
        if (Peek() != '\'' && Peek() != '"')
          throw InputError(path_ + ": header field 'descr': structured or non-string dtype " +
                           Snippet() + " is not supported, expected '<f4', '<f8', '>f4' or '>f8'");
        *descr = ParseString("descr");
        have_descr = true;
      } else if (key == "fortran_order") {
        if (s_.compare(pos_, 4, "True") == 0) {
          *fortran = true;
          pos_ += 4;
        } else if (s_.compare(pos_, 5, "False") == 0) {
          *fortran = false;
          pos_ += 5;
        } else {
          throw InputError(path_ + ": header field 'fortran_order' = " + Snippet() +
                           ": expected True or False");
        }
        have_fortran = true;
      } else if (key == "shape") {
        ParseShape(shape);
        have_shape = true;
      } else {
        throw InputError(path_ + ": header: unknown key '" + key +
                         "', expected 'descr', 'fortran_order', 'shape'");
      }
      Skip();
      if (Peek() == ',') {
        ++pos_;
        continue;
      }
      Skip();
      if (Peek() == '}') break;
      throw InputError(path_ + ": header: expected ',' or '}' at " + Snippet());
    }
    if (!have_descr) throw InputError(path_ + ": header: missing field 'descr'");
    if (!have_fortran) throw InputError(path_ + ": header: missing field 'fortran_order'");
    if (!have_shape) throw InputError(path_ + ": header: missing field 'shape'");
  }

 private:
  char Peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void Skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  std::string Snippet() const { return "'" + s_.substr(pos_, 16) + "'"; }
  void Expect(char c) {
    if (Peek() != c)
      throw InputError(path_ + ": header: expected '" + std::string(1, c) + "' at " + Snippet());
    ++pos_;
  }
  std::string ParseString(const char* what) {
    char q = Peek();
    if (q != '\'' && q != '"')
      throw InputError(path_ + ": header: expected a quoted " + what + " at " + Snippet());
    size_t end = s_.find(q, pos_ + 1);
    if (end == std::string::npos)
      throw InputError(path_ + ": header: unterminated string for " + what);
    std::string out = s_.substr(pos_ + 1, end - pos_ - 1);
    pos_ = end + 1;
    return out;
  }
  void ParseShape(std::vector<size_t>* shape) {
    shape->clear();
    Expect('(');
    while (true) {
      Skip();
      if (Peek() == ')') {
        ++pos_;
        return;
      }
      if (!std::isdigit(static_cast<unsigned char>(Peek())))
        throw InputError(path_ + ": header field 'shape': expected a non-negative integer at " +
                         Snippet());
      size_t v = 0;
      while (std::isdigit(static_cast<unsigned char>(Peek()))) {
        size_t d = static_cast<size_t>(Peek() - '0');
        if (v > (std::numeric_limits<size_t>::max() - d) / 10)
          throw InputError(path_ + ": header field 'shape': dimension overflows");
        v = v * 10 + d;
        ++pos_;
      }
      if (Peek() == 'L') ++pos_;  // Python 2 long suffix
      shape->push_back(v);
      Skip();
      if (Peek() == ',')
        ++pos_;
      else if (Peek() != ')')
        throw InputError(path_ + ": header field 'shape': expected ',' or ')' at " + Snippet());
    }
  }

  const std::string& path_;
  const std::string& s_;
  size_t pos_ = 0;
};

uint32_t ReadLe(const unsigned char* p, int n) {
  uint32_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

bool HostIsLittleEndian() {
  const uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

void WriteAtomic(const std::string& path, const std::string& header, const void* data,
                 size_t bytes) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(tmp + ": cannot open for writing: " + std::strerror(errno));
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    if (bytes) out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw IoError(tmp + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot rename temporary file into place: " + reason);
  }
}

std::string MakeHeader(const char* descr, const std::vector<size_t>& shape) {
  std::string dict = std::string("{'descr': '") + descr +
                     "', 'fortran_order': False, 'shape': " + ShapeString(shape) + ", }";
  // Magic (6) + version (2) + length (2) + dict + padding + '\n', a multiple of 64.
  size_t total = 10 + dict.size() + 1;
  size_t padded = (total + 63) / 64 * 64;
  dict.append(padded - total, ' ');
  dict += '\n';
  if (dict.size() > 65535)
    throw UsageError("WriteNpy: shape " + ShapeString(shape) + ": header too long");
  std::string h("\x93NUMPY\x01\x00", 8);
  h += static_cast<char>(dict.size() & 0xff);
  h += static_cast<char>((dict.size() >> 8) & 0xff);
  return h + dict;
}

size_t Product(const std::vector<size_t>& shape, const std::string& path) {
  size_t n = 1;
  for (size_t d : shape) {
    if (d != 0 && n > std::numeric_limits<size_t>::max() / d)
      throw InputError(path + ": shape " + ShapeString(shape) + ": element count overflows");
    n *= d;
  }
  return n;
}

// The parts of an .npy file: header fields and where the data starts.
struct NpyFile {
  std::string bytes;
  std::string descr;
  bool fortran = false;
  std::vector<size_t> shape;
  size_t data_start = 0;
};

// Parses the header of the .npy bytes `bytes`; `path` names them in errors
// (a file, or an .npz member as "a.npz:weights.npy").
NpyFile ParseNpy(const std::string& path, std::string bytes_in) {
  NpyFile f;
  f.bytes = std::move(bytes_in);
  const std::string& bytes = f.bytes;
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 10 || std::memcmp(bytes.data(), "\x93NUMPY", 6) != 0)
    throw InputError(path + ": magic: not an .npy file (expected \\x93NUMPY, file has " +
                     std::to_string(bytes.size()) + " bytes)");
  const int major = u[6], minor = u[7];
  size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = ReadLe(u + 8, 2);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw InputError(path + ": header: truncated header length");
    header_len = ReadLe(u + 8, 4);
    header_start = 12;
  } else {
    throw InputError(path + ": version " + std::to_string(major) + "." + std::to_string(minor) +
                     ": unsupported, expected 1.0, 2.0 or 3.0");
  }
  if (header_start + header_len > bytes.size())
    throw InputError(path + ": header: length " + std::to_string(header_len) +
                     " exceeds the file size " + std::to_string(bytes.size()) + " (truncated)");
  const std::string header = bytes.substr(header_start, header_len);
  HeaderParser(path, header).Parse(&f.descr, &f.fortran, &f.shape);
  f.data_start = header_start + header_len;
  return f;
}

NpyFile OpenNpy(const std::string& path) {
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParseNpy(path, std::move(bytes));
}

// Reads a C-order array of one 1/8-byte dtype into `out` (host order).
// `little` / `big` are the accepted descr spellings.
template <typename T>
std::vector<T> ReadTyped(const std::string& path, std::vector<size_t>* shape,
                         std::initializer_list<const char*> little,
                         std::initializer_list<const char*> big, const char* expected) {
  NpyFile f = OpenNpy(path);
  bool is_little = false, is_big = false;
  for (const char* d : little) is_little |= f.descr == d;
  for (const char* d : big) is_big |= f.descr == d;
  if (!is_little && !is_big)
    throw InputError(path + ": header field 'descr' = '" + f.descr + "': expected " + expected);
  if (f.fortran && f.shape.size() > 1)
    throw InputError(path + ": header field 'fortran_order' = True: expected C order");
  const size_t n = Product(f.shape, path);
  CheckInputElements(path, "shape " + ShapeString(f.shape), n, sizeof(T));
  const size_t have = f.bytes.size() - f.data_start;
  if (n > std::numeric_limits<size_t>::max() / sizeof(T) || have < n * sizeof(T))
    throw InputError(path + ": data: " + std::to_string(have) + " bytes, expected " +
                     std::to_string(n * sizeof(T)) + " for shape " + ShapeString(f.shape) +
                     " (truncated)");
  std::vector<T> out(n);
  const bool swap = sizeof(T) > 1 && (is_little != HostIsLittleEndian());
  const char* src = f.bytes.data() + f.data_start;
  for (size_t i = 0; i < n; ++i) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, src + i * sizeof(T), sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    std::memcpy(&out[i], b, sizeof(T));
  }
  *shape = f.shape;
  return out;
}

template <typename T>
void WriteTyped(const std::string& path, const std::vector<size_t>& shape, const T* data,
                const char* descr) {
  const size_t n = Product(shape, path);
  std::vector<unsigned char> le(n * sizeof(T));
  for (size_t i = 0; i < n; ++i) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &data[i], sizeof(T));
    if (!HostIsLittleEndian()) std::reverse(b, b + sizeof(T));
    std::memcpy(&le[i * sizeof(T)], b, sizeof(T));
  }
  WriteAtomic(path, MakeHeader(descr, shape), le.data(), le.size());
}

NpyArray ReadNpyFloats(const std::string& path, NpyFile f) {
  const std::string& bytes = f.bytes;
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::string& descr = f.descr;
  const bool fortran = f.fortran;
  NpyArray out;
  out.shape = f.shape;

  int width = 0;
  bool little = true;
  if (descr == "<f4" || descr == "=f4" || descr == "f4") {
    width = 4;
  } else if (descr == "<f8" || descr == "=f8" || descr == "f8") {
    width = 8;
  } else if (descr == ">f4") {
    width = 4;
    little = false;
  } else if (descr == ">f8") {
    width = 8;
    little = false;
  } else {
    throw InputError(path + ": header field 'descr' = '" + descr +
                     "': unsupported dtype, expected '<f4', '<f8', '>f4' or '>f8'");
  }

  const size_t n = Product(out.shape, path);
  CheckInputElements(path, "shape " + ShapeString(out.shape) + " '" + descr + "'", n,
                     static_cast<uint64_t>(width));
  const size_t data_start = f.data_start;
  const size_t have = bytes.size() - data_start;
  if (n > std::numeric_limits<size_t>::max() / width || have < n * width)
    throw InputError(path + ": data: " + std::to_string(have) + " bytes, expected " +
                     std::to_string(n * width) + " for shape " + ShapeString(out.shape) + " '" +
                     descr + "' (truncated)");

  const bool swap = little != HostIsLittleEndian();
  std::vector<float> flat(n);
  const unsigned char* src = u + data_start;
  for (size_t i = 0; i < n; ++i) {
    unsigned char b[8];
    std::memcpy(b, src + i * width, width);
    if (swap) std::reverse(b, b + width);
    if (width == 4) {
      std::memcpy(&flat[i], b, 4);
    } else {
      double d;
      std::memcpy(&d, b, 8);
      if (std::isfinite(d) && std::fabs(d) > static_cast<double>(std::numeric_limits<float>::max()))
        throw InputError(path + ": data[" + std::to_string(i) + "] = " + std::to_string(d) +
                         ": outside the float32 range");
      flat[i] = static_cast<float>(d);
    }
  }

  if (!fortran || out.shape.size() < 2) {
    out.data = std::move(flat);
    return out;
  }
  // Fortran order: the first index varies fastest. Transpose to C order.
  const size_t rank = out.shape.size();
  out.data.resize(n);
  std::vector<size_t> idx(rank, 0);
  std::vector<size_t> c_stride(rank, 1);
  for (size_t k = rank - 1; k > 0; --k) c_stride[k - 1] = c_stride[k] * out.shape[k];
  for (size_t f = 0; f < n; ++f) {
    size_t c = 0;
    for (size_t k = 0; k < rank; ++k) c += idx[k] * c_stride[k];
    out.data[c] = flat[f];
    for (size_t k = 0; k < rank; ++k) {
      if (++idx[k] < out.shape[k]) break;
      idx[k] = 0;
    }
  }
  return out;
}

}  // namespace

NpyArray ReadNpy(const std::string& path) { return ReadNpyFloats(path, OpenNpy(path)); }

NpyArray ReadNpyBytes(const std::string& context, std::string bytes) {
  return ReadNpyFloats(context, ParseNpy(context, std::move(bytes)));
}

NpyHeader ReadNpyHeaderBytes(const std::string& context, std::string bytes) {
  const NpyFile f = ParseNpy(context, std::move(bytes));
  return NpyHeader{f.descr, f.fortran, f.shape};
}

std::vector<std::string> ReadNpyStringsBytes(const std::string& context, std::string bytes) {
  // Longer names than any coefficient's; bounds width * 4 far from overflow.
  constexpr size_t kMaxStringWidth = size_t{1} << 20;
  const NpyFile f = ParseNpy(context, std::move(bytes));
  const std::string& d = f.descr;
  // '<U8' = 8 UTF-32 code units per element; '|S8' = 8 bytes. Shorter
  // strings are padded with NULs (NumPy's fixed-width string dtypes).
  const bool unicode = d.size() >= 3 && (d[0] == '<' || d[0] == '>' || d[0] == '=') && d[1] == 'U';
  const bool bytes_dtype =
      d.size() >= 3 && (d[0] == '|' || d[0] == '<' || d[0] == '>' || d[0] == '=') && d[1] == 'S';
  size_t width = 0;
  if (unicode || bytes_dtype) {
    for (size_t i = 2; i < d.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(d[i]))) {
        width = 0;
        break;
      }
      width = width * 10 + static_cast<size_t>(d[i] - '0');
      if (width > kMaxStringWidth) break;
    }
  }
  if (width > kMaxStringWidth)
    throw InputError(context + ": header field 'descr' = '" + d + "': string width over " +
                     std::to_string(kMaxStringWidth) + " characters");
  if (width == 0)
    throw InputError(context + ": header field 'descr' = '" + d +
                     "': expected a string array ('<U..' as np.array(names) writes, or '|S..')");
  if (f.shape.size() != 1)
    throw InputError(context + ": shape " + ShapeString(f.shape) +
                     ": expected a 1-d array of names");
  const size_t n = f.shape[0];
  const size_t unit = unicode ? 4 : 1;
  CheckInputElements(context, "shape " + ShapeString(f.shape) + " '" + d + "'", n, width * unit);
  const size_t have = f.bytes.size() - f.data_start;
  // n * width * unit may overflow: compare against have / (width * unit).
  if (n > have / (width * unit))
    throw InputError(context + ": data: " + std::to_string(have) + " bytes, expected " +
                     std::to_string(n * width * unit) + " for shape " + ShapeString(f.shape) +
                     " '" + d + "' (truncated)");
  const bool big = d[0] == '>' || (d[0] == '=' && !HostIsLittleEndian());
  std::vector<std::string> out(n);
  const auto* u = reinterpret_cast<const unsigned char*>(f.bytes.data()) + f.data_start;
  for (size_t i = 0; i < n; ++i) {
    std::string& s = out[i];
    for (size_t k = 0; k < width; ++k) {
      if (!unicode) {
        const unsigned char c = u[i * width + k];
        if (c == 0) break;
        s += static_cast<char>(c);
        continue;
      }
      const unsigned char* p = u + (i * width + k) * 4;
      const uint32_t cp =
          big ? (uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | p[3])
              : ReadLe(p, 4);
      if (cp == 0) break;
      // UTF-8 encoding of the code point (RFC 3629).
      if (cp < 0x80) {
        s += static_cast<char>(cp);
      } else if (cp < 0x800) {
        s += static_cast<char>(0xC0 | (cp >> 6));
        s += static_cast<char>(0x80 | (cp & 0x3F));
      } else if (cp < 0x10000) {
        s += static_cast<char>(0xE0 | (cp >> 12));
        s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        s += static_cast<char>(0x80 | (cp & 0x3F));
      } else if (cp < 0x110000) {
        s += static_cast<char>(0xF0 | (cp >> 18));
        s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
        s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        s += static_cast<char>(0x80 | (cp & 0x3F));
      } else {
        throw InputError(context + ": data[" + std::to_string(i) + "]: code point " +
                         std::to_string(cp) + " is not Unicode");
      }
    }
  }
  return out;
}

NpyArray ReadCoefficientSequence(const std::string& path) {
  NpyArray a = ReadNpy(path);
  if (a.shape.size() == 1)
    throw InputError(path + ": shape " + ShapeString(a.shape) +
                     ": rank 1, expected (T, D); reshape a single frame to (1, " +
                     std::to_string(a.shape[0]) + ")");
  if (a.shape.size() != 2)
    throw InputError(path + ": shape " + ShapeString(a.shape) + ": rank " +
                     std::to_string(a.shape.size()) + ", expected 2 (T, D)");
  return a;
}

void WriteNpy(const std::string& path, const std::vector<size_t>& shape, const float* data) {
  const size_t n = Product(shape, path);
  std::vector<unsigned char> le(n * 4);
  for (size_t i = 0; i < n; ++i) {
    uint32_t v;
    std::memcpy(&v, &data[i], 4);
    for (int b = 0; b < 4; ++b) le[i * 4 + b] = static_cast<unsigned char>(v >> (8 * b));
  }
  WriteAtomic(path, MakeHeader("<f4", shape), le.data(), le.size());
}

void WriteNpyU8(const std::string& path, const std::vector<size_t>& shape,
                const unsigned char* data) {
  const size_t n = Product(shape, path);
  WriteAtomic(path, MakeHeader("|u1", shape), data, n);
}

}  // namespace ae

namespace ae {

void WriteNpyF64(const std::string& path, const std::vector<size_t>& shape, const double* data) {
  WriteTyped(path, shape, data, "<f8");
}

void WriteNpyI64(const std::string& path, const std::vector<size_t>& shape, const int64_t* data) {
  WriteTyped(path, shape, data, "<i8");
}

std::vector<double> ReadNpyF64(const std::string& path, std::vector<size_t>* shape) {
  return ReadTyped<double>(path, shape, {"<f8", "=f8", "f8"}, {">f8"}, "'<f8' (float64)");
}

std::vector<int64_t> ReadNpyI64(const std::string& path, std::vector<size_t>* shape) {
  return ReadTyped<int64_t>(path, shape, {"<i8", "=i8", "i8"}, {">i8"}, "'<i8' (int64)");
}

std::vector<unsigned char> ReadNpyU8(const std::string& path, std::vector<size_t>* shape) {
  return ReadTyped<unsigned char>(path, shape, {"|u1", "u1", "<u1", "=u1"}, {">u1"},
                                  "'|u1' (uint8)");
}

}  // namespace ae
