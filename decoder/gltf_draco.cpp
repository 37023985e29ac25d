#include "decoder/gltf_draco.h"

#include <cstring>
#include <memory>

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/mesh/mesh.h>

#include "decoder/error.h"

namespace ae {
namespace {

// One component of a raw attribute value as a double.
double RawComponent(const unsigned char* p, draco::DataType type) {
  switch (type) {
#define AE_DRACO_CASE(dt, T)       \
  case draco::dt: {                \
    T v;                           \
    std::memcpy(&v, p, sizeof(T)); \
    return static_cast<double>(v); \
  }
    AE_DRACO_CASE(DT_INT8, int8_t)
    AE_DRACO_CASE(DT_UINT8, uint8_t)
    AE_DRACO_CASE(DT_INT16, int16_t)
    AE_DRACO_CASE(DT_UINT16, uint16_t)
    AE_DRACO_CASE(DT_INT32, int32_t)
    AE_DRACO_CASE(DT_UINT32, uint32_t)
    AE_DRACO_CASE(DT_INT64, int64_t)
    AE_DRACO_CASE(DT_UINT64, uint64_t)
    AE_DRACO_CASE(DT_FLOAT32, float)
    AE_DRACO_CASE(DT_FLOAT64, double)
#undef AE_DRACO_CASE
    case draco::DT_BOOL:
      return p[0] ? 1.0 : 0.0;
    default:
      return 0.0;
  }
}

}  // namespace

DracoPrimitive DecodeDracoPrimitive(const unsigned char* data, size_t size,
                                    const std::map<int, std::string>& names,
                                    const std::string& where) {
  auto fail = [&](const std::string& what) { throw InputError(where + ": " + what); };
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok())
    fail("not a Draco bitstream (" + std::to_string(size) +
         " bytes): " + type.status().error_msg_string());
  if (type.value() != draco::TRIANGULAR_MESH)
    fail("the Draco data is a point cloud, expected a triangle mesh");
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok())
    fail("Draco cannot decode the " + std::to_string(size) +
         " compressed bytes: " + decoded.status().error_msg_string());
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();

  DracoPrimitive out;
  out.point_count = mesh->num_points();
  out.indices.reserve(static_cast<size_t>(mesh->num_faces()) * 3);
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
    const auto& face = mesh->face(f);
    for (int k = 0; k < 3; ++k) out.indices.push_back(face[k].value());
  }
  for (const auto& [id, name] : names) {
    const draco::PointAttribute* attr = mesh->GetAttributeByUniqueId(static_cast<uint32_t>(id));
    if (!attr)
      fail("attributes." + name + ": Draco attribute id " + std::to_string(id) +
           " not in the compressed mesh (it has " + std::to_string(mesh->num_attributes()) +
           " attributes)");
    DracoAttribute a;
    a.components = attr->num_components();
    const draco::DataType dt = attr->data_type();
    a.is_integer = dt != draco::DT_FLOAT32 && dt != draco::DT_FLOAT64;
    const size_t cs = draco::DataTypeLength(dt);
    if (a.components < 1 || cs == 0)
      fail("attributes." + name + ": Draco attribute id " + std::to_string(id) +
           " has no components or an unknown data type");
    a.values.resize(out.point_count * a.components);
    std::vector<unsigned char> value(cs * a.components);
    for (draco::PointIndex p(0); p < mesh->num_points(); ++p) {
      attr->GetValue(attr->mapped_index(p), value.data());
      for (int c = 0; c < a.components; ++c)
        a.values[static_cast<size_t>(p.value()) * a.components + c] =
            RawComponent(value.data() + c * cs, dt);
    }
    out.attributes.emplace(id, std::move(a));
  }
  return out;
}

}  // namespace ae
