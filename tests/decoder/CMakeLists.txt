# Tests for decoder/ (see tests/CMakeLists.txt for ae_add_test).
ae_add_test(NAME npy_test SOURCES npy_test.cpp LIBS ae_decoder LABEL fast)
ae_add_test(NAME decoder_test SOURCES decoder_test.cpp LIBS ae_decoder LABEL fast)
ae_add_test(NAME gltf_loader_test SOURCES gltf_loader_test.cpp
  LIBS ae_decoder TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json LABEL fast)
ae_add_test(NAME texture_basis_test SOURCES texture_basis_test.cpp
  LIBS ae_decoder TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO
  LABEL fast)
