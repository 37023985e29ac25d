# libzip (Debian libzip-dev) reads .npz coefficient archives. Through
# pkg-config: Debian's libzip CMake config also requires the zipcmp tools.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)

add_library(ae_decoder
  avatar.cpp
  gltf_loader.cpp
  texture_basis.cpp
  decoder.cpp
  npy.cpp
  atomic_file.cpp
  coefficient_file.cpp
  coefficient_names.cpp
  resample.cpp
)
target_link_libraries(ae_decoder
  PUBLIC ae_root glm::glm
  PRIVATE ae_warnings TinyGLTF::TinyGLTF OpenEXR::OpenEXR OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json
          PkgConfig::LIBZIP)
