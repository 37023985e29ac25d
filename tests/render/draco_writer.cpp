#include "tests/render/draco_writer.h"

#include <stdexcept>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

namespace ae::test {

std::string EncodeDracoMesh(const std::map<std::string, DracoAttributeInput>& attributes,
                            size_t points, const std::vector<uint32_t>& indices,
                            std::map<std::string, int>* ids) {
  draco::Mesh mesh;
  mesh.set_num_points(static_cast<uint32_t>(points));
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  for (const auto& [name, in] : attributes) {
    const draco::GeometryAttribute::Type type =
        name == "POSITION"                ? draco::GeometryAttribute::POSITION
        : name == "NORMAL"                ? draco::GeometryAttribute::NORMAL
        : name.rfind("TEXCOORD_", 0) == 0 ? draco::GeometryAttribute::TEX_COORD
                                          : draco::GeometryAttribute::GENERIC;
    if (in.values.size() != points * in.components)
      throw std::runtime_error("EncodeDracoMesh: " + name + " has the wrong size");
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, static_cast<int8_t>(in.components), draco::DT_FLOAT32, false,
            sizeof(float) * in.components, 0);
    const int id = mesh.AddAttribute(ga, /*identity_mapping=*/true, static_cast<uint32_t>(points));
    for (size_t i = 0; i < points; ++i)
      mesh.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)),
                                            &in.values[i * in.components]);
    encoder.SetAttributeQuantization(type, in.quantization_bits);
    (*ids)[name] = static_cast<int>(mesh.attribute(id)->unique_id());
  }
  for (size_t t = 0; t + 2 < indices.size(); t += 3)
    mesh.AddFace({draco::PointIndex(indices[t]), draco::PointIndex(indices[t + 1]),
                  draco::PointIndex(indices[t + 2])});
  draco::EncoderBuffer out;
  const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &out);
  if (!status.ok()) throw std::runtime_error("EncodeDracoMesh: " + status.error_msg_string());
  return std::string(out.data(), out.size());
}

}  // namespace ae::test
