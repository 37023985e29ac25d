// NumPy .npy files (format versions 1.0, 2.0 and 3.0), as np.save writes them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ae {

// An N-d float32 array in C (row-major) order.
struct NpyArray {
  std::vector<size_t> shape;
  std::vector<float> data;
  size_t rows() const { return shape.empty() ? 0 : shape[0]; }
  size_t cols() const { return shape.size() < 2 ? 1 : shape[1]; }
};

// Reads a float32 or float64 array ('<f4', '<f8', '>f4', '>f8'), C or Fortran
// order, any rank, converting to float32 C order. float64 values outside the
// float32 range are an error. Anything else (other dtype, truncated data, bad
// header) throws ae::Error naming the file and the header field.
NpyArray ReadNpy(const std::string& path);

// The same on the bytes of an .npy held in memory (an .npz member);
// `context` names them in errors, e.g. "a.npz:weights.npy".
NpyArray ReadNpyBytes(const std::string& context, std::string bytes);

// The header fields of an .npy in memory: dtype descr ('<f4', '<U12', ...),
// order and shape. Throws ae::Error(kInput) for a bad header.
struct NpyHeader {
  std::string descr;
  bool fortran = false;
  std::vector<size_t> shape;
};
NpyHeader ReadNpyHeaderBytes(const std::string& context, std::string bytes);

// A 1-d array of fixed-width strings, as NumPy writes them: '<U{n}' (UTF-32,
// what np.array(list_of_str) makes; returned as UTF-8) or '|S{n}' (bytes).
// Trailing NUL padding is dropped. Another dtype or rank throws
// ae::Error(kInput) naming `context` and the field.
std::vector<std::string> ReadNpyStringsBytes(const std::string& context, std::string bytes);

// Reads a (T, D) coefficient sequence: ReadNpy plus a rank check. A rank-1
// array is an error (the message suggests reshaping to (1, D)).
NpyArray ReadCoefficientSequence(const std::string& path);

// Writes a float32 C-order array atomically (temporary file + rename).
void WriteNpy(const std::string& path, const std::vector<size_t>& shape, const float* data);
// Same for uint8 ('|u1'), used for visibility masks.
void WriteNpyU8(const std::string& path, const std::vector<size_t>& shape,
                const unsigned char* data);
// Same for float64 ('<f8') and int64 ('<i8'): per-frame statistics that must
// round-trip exactly (results are merged from them bit for bit).
void WriteNpyF64(const std::string& path, const std::vector<size_t>& shape, const double* data);
void WriteNpyI64(const std::string& path, const std::vector<size_t>& shape, const int64_t* data);

// Exact typed readers for C-order arrays of one dtype: float64 ('<f8'/'>f8'),
// int64 ('<i8'/'>i8') and uint8 ('|u1'). `shape` receives the shape. Another
// dtype, Fortran order, a bad header or truncated data throws ae::Error(kInput)
// naming the file and the field.
std::vector<double> ReadNpyF64(const std::string& path, std::vector<size_t>* shape);
std::vector<int64_t> ReadNpyI64(const std::string& path, std::vector<size_t>* shape);
std::vector<unsigned char> ReadNpyU8(const std::string& path, std::vector<size_t>* shape);

}  // namespace ae
