# Built-in assets are generated at build time by code in this folder
# (assets/generator); nothing generated is committed.

# ae_assets: the built-in avatar names/paths and the ARKit expression
# distributions (plausible sampler, realistic model, the selectable mix).
add_library(ae_assets
  arkit.cpp
  builtin.cpp
  expression_sampler.cpp
  realistic_expressions.cpp
  expression_distribution.cpp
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

# Every generated file that tests and baselines depend on is checked against
# its SHA-256 in assets/generated.sha256 (verify_generated.cmake): a machine
# that generates other bytes stops here with one line per file.
set(AE_ASSET_HASHES ${CMAKE_CURRENT_SOURCE_DIR}/generated.sha256)
set(AE_VERIFY_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/verify_generated.cmake)
set_property(GLOBAL PROPERTY AE_HASH_UPDATE_COMMANDS "")

# ae_generated_target(TARGET GROUP FILE...): TARGET (part of ALL) is done when
# the FILEs (absolute paths under AE_ASSET_BUILD_DIR/GROUP, made by a custom
# command of this folder) exist and match the committed hashes;
# TARGET_generated only makes them (the update_asset_hashes target uses it).
function(ae_generated_target target group)
  set(rel "")
  foreach(f ${ARGN})
    file(RELATIVE_PATH r ${AE_ASSET_BUILD_DIR} ${f})
    list(APPEND rel ${r})
  endforeach()
  string(JOIN "|" joined ${rel})
  set(stamp ${AE_ASSET_BUILD_DIR}/.verified/${group}.stamp)
  add_custom_target(${target}_generated DEPENDS ${ARGN})
  add_custom_command(
    OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DROOT=${AE_ASSET_BUILD_DIR} -DHASHES=${AE_ASSET_HASHES}
            -DGROUP=${group} -DFILES=${joined} -DSTAMP=${stamp} -P ${AE_VERIFY_SCRIPT}
    DEPENDS ${ARGN} ${AE_ASSET_HASHES} ${AE_VERIFY_SCRIPT}
    COMMENT "Checking the generated ${group} against assets/generated.sha256"
    VERBATIM)
  add_custom_target(${target} ALL DEPENDS ${stamp})
  add_dependencies(${target} ${target}_generated)
  set_property(GLOBAL APPEND PROPERTY AE_HASH_UPDATE_COMMANDS
    COMMAND ${CMAKE_COMMAND} -DROOT=${AE_ASSET_BUILD_DIR} -DHASHES=${AE_ASSET_HASHES}
            -DGROUP=${group} -DFILES=${joined} -DUPDATE=ON -P ${AE_VERIFY_SCRIPT})
  set_property(GLOBAL APPEND PROPERTY AE_HASH_UPDATE_TARGETS ${target}_generated)
endfunction()

# Generate at build time; re-runs only when the generator changes.
set(AE_AVATAR_NAMES amara kenji lukas)
set(AE_AVATAR_OUTPUTS ${AE_ASSET_BUILD_DIR}/avatars/landmark_scheme.json)
foreach(n ${AE_AVATAR_NAMES})
  foreach(f ${n}.gltf ${n}.bin ${n}_albedo.png ${n}_basis.exr ${n}.ibug-68.anchors.json)
    list(APPEND AE_AVATAR_OUTPUTS ${AE_ASSET_BUILD_DIR}/avatars/${n}/${f})
  endforeach()
endforeach()
add_custom_command(
  OUTPUT ${AE_AVATAR_OUTPUTS}
  COMMAND ae_make_avatars --out ${AE_ASSET_BUILD_DIR}
  DEPENDS ae_make_avatars
  COMMENT "Generating the built-in avatars (amara, kenji, lukas)"
  VERBATIM)
ae_generated_target(avatars avatars ${AE_AVATAR_OUTPUTS})

# The shipped landmark schemes (assets/schemes/NAME.json), found by name in
# AssetDir()/schemes (landmarks/anchors.h).
set(AE_SCHEME_FILES avatar-eval-100.json ibug-68.json)
set(AE_SCHEME_OUTPUTS)
foreach(f ${AE_SCHEME_FILES})
  add_custom_command(
    OUTPUT ${AE_ASSET_BUILD_DIR}/schemes/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/schemes/${f}
            ${AE_ASSET_BUILD_DIR}/schemes/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/schemes/${f}
    COMMENT "Installing landmark scheme ${f}")
  list(APPEND AE_SCHEME_OUTPUTS ${AE_ASSET_BUILD_DIR}/schemes/${f})
endforeach()
add_custom_target(landmark_schemes ALL DEPENDS ${AE_SCHEME_OUTPUTS})
add_dependencies(avatars landmark_schemes)

# Demo sequences (assets/demo).
add_subdirectory(demo)

# The trained image landmark model (landmarks/README.md) ships in
# assets/landmarks/: training takes ~15 min on 2 cores, longer than a set-up
# should. It is installed beside the generated avatars.
set(AE_LANDMARK_MODEL_FILES kazemi100.dat kazemi100.dat.mouth.dat kazemi100.dat.shape.npy
    kazemi100.dat.json
    # The CNN stages of the mouth and their shape heads (landmarks/cnn_part.h,
    # landmarks/cnn/).
    kazemi100.dat.mouth.cnn1.onnx kazemi100.dat.mouth.cnn1.onnx.json
    kazemi100.dat.mouth.cnn1.shape.onnx
    kazemi100.dat.mouth.cnn2.onnx kazemi100.dat.mouth.cnn2.onnx.json
    kazemi100.dat.mouth.cnn2.shape.onnx)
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
ae_generated_target(landmark_model landmarks ${AE_LANDMARK_MODEL_OUTPUTS})

# The neural demo avatar (assets/neural/README.md). Its template is amara
# simplified by gltfpack (meshoptimizer: -si 0.12 keeps ~12% of the
# triangles, -noq keeps the kept vertices' positions bit for bit, -km the
# material names), generated here and hash-checked like every generated file,
# because the committed decoder's vertex indices refer to its vertex order.
# The decoder, its vertex list, anchors, codes and landmark model are
# committed in assets/neural/amara_dam/ (training takes longer than a set-up
# should) and installed beside it.
find_program(AE_GLTFPACK gltfpack REQUIRED)
set(AE_DAM_SRC ${CMAKE_CURRENT_SOURCE_DIR}/neural/amara_dam)
set(AE_DAM_DIR ${AE_ASSET_BUILD_DIR}/neural/amara_dam)
set(AE_DAM_TEMPLATE ${AE_DAM_DIR}/amara_dam.gltf ${AE_DAM_DIR}/amara_dam.bin
    ${AE_DAM_DIR}/amara_albedo.png)
add_custom_command(
  OUTPUT ${AE_DAM_TEMPLATE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AE_DAM_DIR}
  COMMAND ${AE_GLTFPACK} -i ${AE_ASSET_BUILD_DIR}/avatars/amara/amara.gltf
          -o ${AE_DAM_DIR}/amara_dam.gltf -si 0.12 -noq -km
  COMMAND ${CMAKE_COMMAND} -E copy ${AE_ASSET_BUILD_DIR}/avatars/amara/amara_albedo.png
          ${AE_DAM_DIR}/amara_albedo.png
  DEPENDS ${AE_ASSET_BUILD_DIR}/avatars/amara/amara.gltf
          ${AE_ASSET_BUILD_DIR}/avatars/amara/amara.bin
          ${AE_ASSET_BUILD_DIR}/avatars/amara/amara_albedo.png
  COMMENT "Simplifying amara with gltfpack into the neural demo avatar's template"
  VERBATIM)
set(AE_DAM_FILES amara_dam.json amara_dam.onnx amara_dam.moving.npy amara_dam.anchors.json
    amara_dam.kazemi.dat amara_dam.kazemi.dat.mouth.dat amara_dam.kazemi.dat.shape.npy
    amara_dam.kazemi.dat.json)
set(AE_DAM_OUTPUTS ${AE_DAM_TEMPLATE})
foreach(f ${AE_DAM_FILES})
  add_custom_command(
    OUTPUT ${AE_DAM_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${AE_DAM_SRC}/${f} ${AE_DAM_DIR}/${f}
    DEPENDS ${AE_DAM_SRC}/${f}
    COMMENT "Installing neural demo avatar file ${f}")
  list(APPEND AE_DAM_OUTPUTS ${AE_DAM_DIR}/${f})
endforeach()
ae_generated_target(neural_avatar neural ${AE_DAM_OUTPUTS})
# The template's rule depends on amara's files, the outputs of the avatars'
# rule: with the Makefile generator each target that lists a rule's outputs
# runs the rule itself, so the avatars must be made first, never alongside.
add_dependencies(neural_avatar_generated avatars_generated)
add_dependencies(neural_avatar avatars)

# Rewrites assets/generated.sha256 from what this build generates: run it after
# changing a generator on purpose, and commit the file with the change.
get_property(update_commands GLOBAL PROPERTY AE_HASH_UPDATE_COMMANDS)
get_property(update_targets GLOBAL PROPERTY AE_HASH_UPDATE_TARGETS)
add_custom_target(update_asset_hashes ${update_commands}
  COMMENT "Rewriting assets/generated.sha256 from the generated files"
  VERBATIM)
add_dependencies(update_asset_hashes ${update_targets})
