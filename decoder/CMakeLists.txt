# libzip (Debian libzip-dev) reads .npz coefficient archives. Through
# pkg-config: Debian's libzip CMake config also requires the zipcmp tools.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# EXT_meshopt_compression (Debian libmeshoptimizer-dev) and
# KHR_draco_mesh_compression (Debian libdraco-dev) for the glTF loader.
find_package(meshoptimizer REQUIRED)
find_package(draco REQUIRED)
# OBJ template meshes (Debian libtinyobjloader-dev), the double-precision
# build so coordinates parse to the nearest double before our float cast.
find_package(tinyobjloader REQUIRED)
# Neural avatars: OpenCV dnn runs the ONNX decoder; the ONNX project's own
# protobuf classes (Debian libonnx-dev) read what the file declares (opset,
# input and output shapes), which OpenCV does not expose.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
# Debian's libdraco (shared and static) carries its own copy of tinygltf, a
# different version whose symbols would replace libtinygltf's in our
# binaries. So Draco lives in a small shared library of ours that links
# libdraco.a with its symbols hidden (--exclude-libs): it exports only our
# own symbols (ae::DecodeDracoPrimitive).
add_library(ae_draco SHARED gltf_draco.cpp)
target_link_libraries(ae_draco PRIVATE ae_root ae_warnings draco::draco_static)
target_link_options(ae_draco PRIVATE "LINKER:--exclude-libs,ALL")

add_library(ae_decoder
  avatar.cpp
  gltf_loader.cpp
  gltf_meshopt.cpp
  texture_transform.cpp
  texture_basis.cpp
  decoder.cpp
  lip_contact.cpp
  npy.cpp
  input_limits.cpp
  exr_header_check.cpp
  atomic_file.cpp
  coefficient_file.cpp
  coefficient_names.cpp
  resample.cpp
  obj_reader.cpp
  ply_reader.cpp
  template_mesh.cpp
  vertex_normals.cpp
  neural/neural_avatar.cpp
  neural/neural_model.cpp
  neural/neural_network.cpp
  neural/onnx_info.cpp
)
# The morph-target sums vectorize; no FMA contraction keeps each component's
# a + w * d the same two roundings on every ISA a build may target.
set_source_files_properties(decoder.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_link_libraries(ae_decoder
  PUBLIC ae_root glm::glm
  PRIVATE ae_warnings TinyGLTF::TinyGLTF OpenEXR::OpenEXR OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json
          PkgConfig::LIBZIP
          meshoptimizer::meshoptimizer ae_draco tinyobjloader::tinyobjloader_double
          ${OpenCV_LIBS} onnx_proto)
