#include "decoder/gltf_meshopt.h"

#include <meshoptimizer.h>

#include "decoder/error.h"

namespace ae {

std::vector<unsigned char> DecodeMeshoptView(const MeshoptView& view, const unsigned char* data,
                                             size_t size, const std::string& where) {
  const std::string stride = std::to_string(view.byte_stride);
  auto fail = [&](const std::string& what) { throw InputError(where + ": " + what); };
  if (view.mode == "ATTRIBUTES") {
    if (view.byte_stride == 0 || view.byte_stride % 4 != 0 || view.byte_stride > 256)
      fail("mode ATTRIBUTES with byteStride " + stride + ": must be a multiple of 4 in [4, 256]");
  } else if (view.mode == "TRIANGLES" || view.mode == "INDICES") {
    if (view.byte_stride != 2 && view.byte_stride != 4)
      fail("mode " + view.mode + " with byteStride " + stride + ": must be 2 or 4");
    if (view.mode == "TRIANGLES" && view.count % 3 != 0)
      fail("mode TRIANGLES with count " + std::to_string(view.count) + ": must be a multiple of 3");
  } else {
    fail("mode '" + view.mode + "': expected ATTRIBUTES, TRIANGLES or INDICES");
  }
  if (view.filter != "NONE") {
    if (view.mode != "ATTRIBUTES")
      fail("filter '" + view.filter + "' with mode " + view.mode +
           ": filters apply to ATTRIBUTES only");
    if (view.filter == "OCTAHEDRAL") {
      if (view.byte_stride != 4 && view.byte_stride != 8)
        fail("filter 'OCTAHEDRAL' with byteStride " + stride + ": must be 4 or 8");
    } else if (view.filter == "QUATERNION") {
      if (view.byte_stride != 8)
        fail("filter 'QUATERNION' with byteStride " + stride + ": must be 8");
    } else if (view.filter != "EXPONENTIAL") {
      fail("filter '" + view.filter + "': expected NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL");
    }
  }
  if (view.count > (size_t(1) << 32) || view.count * view.byte_stride > (size_t(1) << 34))
    fail("count " + std::to_string(view.count) + " x byteStride " + stride +
         ": decoded size too large");
  std::vector<unsigned char> out(view.count * view.byte_stride);
  int rc = 0;
  if (view.mode == "ATTRIBUTES") {
    rc = meshopt_decodeVertexBuffer(out.data(), view.count, view.byte_stride, data, size);
  } else if (view.mode == "TRIANGLES") {
    rc = meshopt_decodeIndexBuffer(out.data(), view.count, view.byte_stride, data, size);
  } else {
    rc = meshopt_decodeIndexSequence(out.data(), view.count, view.byte_stride, data, size);
  }
  if (rc != 0)
    fail("mode " + view.mode + ", count " + std::to_string(view.count) + ", byteStride " + stride +
         ": meshoptimizer cannot decode the " + std::to_string(size) + " compressed bytes (error " +
         std::to_string(rc) + ": corrupt or truncated data)");
  if (view.filter == "OCTAHEDRAL") {
    meshopt_decodeFilterOct(out.data(), view.count, view.byte_stride);
  } else if (view.filter == "QUATERNION") {
    meshopt_decodeFilterQuat(out.data(), view.count, view.byte_stride);
  } else if (view.filter == "EXPONENTIAL") {
    meshopt_decodeFilterExp(out.data(), view.count, view.byte_stride);
  }
  return out;
}

}  // namespace ae
