add_library(ae_decoder
  avatar.cpp
  gltf_loader.cpp
  texture_basis.cpp
  decoder.cpp
  npy.cpp
  atomic_file.cpp
)
target_link_libraries(ae_decoder
  PUBLIC ae_root glm::glm
  PRIVATE ae_warnings TinyGLTF::TinyGLTF OpenEXR::OpenEXR OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
