# Built-in assets are generated at build time by code in this folder
# (assets/generator); nothing generated is committed.

# ae_assets: the built-in avatar names/paths and the ARKit expression sampler.
add_library(ae_assets
  arkit.cpp
  builtin.cpp
  expression_sampler.cpp
)
target_link_libraries(ae_assets PUBLIC ae_root ae_decoder PRIVATE ae_warnings)
target_compile_definitions(ae_assets PRIVATE AE_ASSET_BUILD_DIR="${AE_ASSET_BUILD_DIR}")

# The generator (a library so tests can call it, plus the program).
add_library(ae_avatar_generator STATIC
  generator/identity.cpp
  generator/head_shape.cpp
  generator/surface.cpp
  generator/skin_rig.cpp
  generator/parts.cpp
  generator/landmark_scheme.cpp
  generator/avatar_builder.cpp
  generator/texture_painter.cpp
  generator/gltf_export.cpp
)
target_link_libraries(ae_avatar_generator
  PUBLIC ae_assets ae_decoder glm::glm
  PRIVATE ae_warnings TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)

add_executable(ae_make_avatars generator/main.cpp)
target_link_libraries(ae_make_avatars PRIVATE ae_avatar_generator ae_warnings)

# Generate at build time; re-runs only when the generator changes.
set(AE_AVATAR_NAMES amara kenji lukas)
set(AE_AVATAR_OUTPUTS ${AE_ASSET_BUILD_DIR}/avatars/landmark_scheme.json)
foreach(n ${AE_AVATAR_NAMES})
  foreach(f ${n}.gltf ${n}.bin ${n}_albedo.png ${n}_basis.exr)
    list(APPEND AE_AVATAR_OUTPUTS ${AE_ASSET_BUILD_DIR}/avatars/${n}/${f})
  endforeach()
endforeach()
add_custom_command(
  OUTPUT ${AE_AVATAR_OUTPUTS}
  COMMAND ae_make_avatars --out ${AE_ASSET_BUILD_DIR}
  DEPENDS ae_make_avatars
  COMMENT "Generating the built-in avatars (amara, kenji, lukas)"
  VERBATIM)
add_custom_target(avatars ALL DEPENDS ${AE_AVATAR_OUTPUTS})

# Demo sequences (assets/demo).
add_subdirectory(demo)

# The trained image landmark model (landmarks/README.md) ships in
# assets/landmarks/: training takes ~15 min on 2 cores, longer than a set-up
# should. It is installed beside the generated avatars.
set(AE_LANDMARK_MODEL_FILES kazemi100.dat kazemi100.dat.mouth.dat kazemi100.dat.shape.npy)
set(AE_LANDMARK_MODEL_OUTPUTS)
foreach(f ${AE_LANDMARK_MODEL_FILES})
  add_custom_command(
    OUTPUT ${AE_ASSET_BUILD_DIR}/landmarks/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/landmarks/${f}
            ${AE_ASSET_BUILD_DIR}/landmarks/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/landmarks/${f}
    COMMENT "Installing landmark model ${f}")
  list(APPEND AE_LANDMARK_MODEL_OUTPUTS ${AE_ASSET_BUILD_DIR}/landmarks/${f})
endforeach()
add_custom_target(landmark_model ALL DEPENDS ${AE_LANDMARK_MODEL_OUTPUTS})
