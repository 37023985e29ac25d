# Tests for render/ (see tests/CMakeLists.txt for ae_add_test).
add_library(ae_render_test_scenes STATIC test_scenes.cpp)
target_link_libraries(ae_render_test_scenes PUBLIC ae_decoder PRIVATE ae_warnings)

ae_add_test(NAME render_camera_test SOURCES camera_test.cpp
  LIBS ae_render ae_render_test_scenes)
ae_add_test(NAME render_renderer_test SOURCES renderer_test.cpp
  LIBS ae_render ae_render_test_scenes)
ae_add_test(NAME render_image_io_test SOURCES image_io_test.cpp
  LIBS ae_render OpenEXR::OpenEXR)
ae_add_test(NAME render_golden_test SOURCES golden_test.cpp
  LIBS ae_render ae_render_test_scenes)

if(AE_BUILD_BENCHMARKS)
  # Not a ctest test: run it by hand (see render_benchmark.cpp).
  add_executable(render_benchmark render_benchmark.cpp)
  target_link_libraries(render_benchmark PRIVATE ae_render ae_warnings benchmark::benchmark)
endif()
# The Draco variant is written with libdraco's encoder, from a shared library
# that hides libdraco.a's symbols (its bundled tinygltf must not replace
# libtinygltf's; see decoder/CMakeLists.txt).
find_package(draco REQUIRED)
add_library(ae_test_draco_writer SHARED draco_writer.cpp)
target_link_libraries(ae_test_draco_writer PRIVATE ae_root ae_warnings draco::draco_static)
target_link_options(ae_test_draco_writer PRIVATE "LINKER:--exclude-libs,ALL")
ae_add_test(NAME render_gltf_variants_test SOURCES gltf_variants_test.cpp
  LIBS ae_render ae_decoder ae_test_draco_writer nlohmann_json::nlohmann_json LABEL slow)

# Every CPU-dispatched kernel gives the same bytes (on the default avatar).
ae_add_test(NAME render_kernel_dispatch_test SOURCES kernel_dispatch_test.cpp
  LIBS ae_render ae_assets)
add_dependencies(render_kernel_dispatch_test avatars)

# The oracle's visibility scene against Renderer::Visible on the built-ins.
ae_add_test(NAME render_visibility_scene_test SOURCES visibility_scene_test.cpp
  LIBS ae_render ae_assets)
add_dependencies(render_visibility_scene_test avatars demo_sequences)

# Single pixels traced on demand are the full render's pixels.
ae_add_test(NAME render_pixels_test SOURCES render_pixels_test.cpp LIBS ae_render)
add_dependencies(render_pixels_test avatars)
