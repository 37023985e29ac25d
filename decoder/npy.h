// NumPy .npy files (format versions 1.0, 2.0 and 3.0), as np.save writes them.
#pragma once

#include <cstddef>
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

// Reads a (T, D) coefficient sequence: ReadNpy plus a rank check. A rank-1
// array is an error (the message suggests reshaping to (1, D)).
NpyArray ReadCoefficientSequence(const std::string& path);

// Writes a float32 C-order array atomically (temporary file + rename).
void WriteNpy(const std::string& path, const std::vector<size_t>& shape, const float* data);
// Same for uint8 ('|u1'), used for visibility masks.
void WriteNpyU8(const std::string& path, const std::vector<size_t>& shape,
                const unsigned char* data);

}  // namespace ae
