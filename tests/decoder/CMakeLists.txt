# Tests for decoder/ (see tests/CMakeLists.txt for ae_add_test).
ae_add_test(NAME npy_test SOURCES npy_test.cpp LIBS ae_decoder LABEL fast)
ae_add_test(NAME decoder_test SOURCES decoder_test.cpp LIBS ae_decoder LABEL fast)
ae_add_test(NAME gltf_loader_test SOURCES gltf_loader_test.cpp
  LIBS ae_decoder TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json LABEL fast)
ae_add_test(NAME texture_basis_test SOURCES texture_basis_test.cpp
  LIBS ae_decoder TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO
  LABEL fast)
# Coefficient files (NumPy / Python written at test time), names, resampling.
ae_add_test(NAME coefficient_file_test SOURCES coefficient_file_test.cpp LIBS ae_decoder LABEL fast)
ae_add_test(NAME coefficient_names_test SOURCES coefficient_names_test.cpp LIBS ae_decoder
  LABEL fast)
ae_add_test(NAME resample_test SOURCES resample_test.cpp LIBS ae_decoder LABEL fast)
find_package(meshoptimizer REQUIRED)
ae_add_test(NAME gltf_extensions_test SOURCES gltf_extensions_test.cpp
  LIBS ae_decoder TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer
  LABEL fast)
# Lip contact step and its glTF declaration (extras.avatar_eval.lipContact).
ae_add_test(NAME lip_contact_test SOURCES lip_contact_test.cpp
  LIBS ae_decoder TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json LABEL fast)
# Template meshes (OBJ, PLY; NumPy- and Blender-style files) for vertex models.
ae_add_test(NAME template_mesh_test SOURCES template_mesh_test.cpp LIBS ae_decoder LABEL fast)
# Neural avatars: ONNX decoders written by python3-onnx at test time
# (write_onnx_decoders.py); the linear-model copy renders, so it is slow.
ae_add_test(NAME neural_decoder_test SOURCES neural_decoder_test.cpp
  LIBS ae_decoder ae_render ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  SLOW_CASES "NeuralAvatar.AnOnnxCopyOfTheLinearModelMatchesTheGltfDecoder")
# Input size limits (decoder/input_limits.h) on every reader that allocates
# what a file claims, and the inputs the fuzz harnesses found bugs with.
ae_add_test(NAME input_limits_test SOURCES input_limits_test.cpp
  LIBS ae_decoder nlohmann_json::nlohmann_json LABEL fast)
ae_add_test(NAME decoder_fuzz_regressions_test SOURCES fuzz_regressions_test.cpp
  LIBS ae_decoder ae_assets LABEL fast)
