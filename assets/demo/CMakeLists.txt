# Demo sequences, generated at build time into ${AE_ASSET_BUILD_DIR}/demo.
add_executable(ae_make_expression_sweep make_expression_sweep.cpp)
target_link_libraries(ae_make_expression_sweep PRIVATE ae_assets ae_decoder ae_warnings)

set(AE_DEMO_DIR ${AE_ASSET_BUILD_DIR}/demo)
set(AE_SWEEP ${AE_DEMO_DIR}/expression_sweep.npy)
add_custom_command(
  OUTPUT ${AE_SWEEP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AE_DEMO_DIR}
  COMMAND ae_make_expression_sweep ${AE_SWEEP}
  DEPENDS ae_make_expression_sweep
  COMMENT "Writing the demo expression sweep")

# Speech synthesis for the demo data (Debian: libespeak-ng-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ESPEAKNG REQUIRED IMPORTED_TARGET espeak-ng)

# ae_demo_data: speech audio and curves, facial behaviours, the scripts and
# the degradations (a library so tests can call it).
add_library(ae_demo_data STATIC
  speech_audio.cpp
  speech_curves.cpp
  face_behaviours.cpp
  demo_scripts.cpp
  demo_sequence.cpp
  degradations.cpp
)
target_link_libraries(ae_demo_data
  PUBLIC ae_assets ae_decoder
  PRIVATE ae_warnings PkgConfig::ESPEAKNG nlohmann_json::nlohmann_json)

add_executable(ae_make_demo make_demo.cpp)
target_link_libraries(ae_make_demo PRIVATE ae_demo_data ae_warnings nlohmann_json::nlohmann_json)

# Keep in step with DemoScripts() (demo_scripts.cpp) and DemoModels()
# (degradations.cpp).
set(AE_DEMO_SEQUENCES amara_descriptive amara_conversation kenji_descriptive
    kenji_conversation lukas_descriptive lukas_conversation)
set(AE_DEMO_MODELS copy delay_40ms delay_80ms delay_160ms smooth_s2 smooth_s4 smooth_s8
    noise_0.02 noise_0.05 noise_0.10 frozen_upper mean_face)
set(AE_DEMO_OUTPUTS ${AE_DEMO_DIR}/manifest.json)
foreach(s ${AE_DEMO_SEQUENCES})
  list(APPEND AE_DEMO_OUTPUTS ${AE_DEMO_DIR}/gt/${s}.npy ${AE_DEMO_DIR}/audio/${s}.wav
       ${AE_DEMO_DIR}/phonemes/${s}.json)
  foreach(m ${AE_DEMO_MODELS})
    list(APPEND AE_DEMO_OUTPUTS ${AE_DEMO_DIR}/predictions/${m}/${s}.npy)
  endforeach()
endforeach()
add_custom_command(
  OUTPUT ${AE_DEMO_OUTPUTS}
  COMMAND ae_make_demo --out ${AE_DEMO_DIR}
  DEPENDS ae_make_demo
  COMMENT "Generating the demo data (speech, ground truth, degraded predictions, manifest)"
  VERBATIM)

ae_generated_target(demo_sequences demo ${AE_SWEEP} ${AE_DEMO_OUTPUTS})

# The neural demo (assets/neural/README.md): the demo GT window encoded into
# the neural demo avatar's codes (committed) and its code-space degradations.
add_executable(ae_make_neural_demo make_neural_demo.cpp)
target_link_libraries(ae_make_neural_demo PRIVATE ae_demo_data ae_warnings nlohmann_json::nlohmann_json)
set(AE_NEURAL_DEMO_DIR ${AE_ASSET_BUILD_DIR}/neural_demo)
set(AE_NEURAL_DEMO_CODES ${PROJECT_SOURCE_DIR}/assets/neural/amara_dam/amara_dam.window_codes.npy)
# Keep in step with CodeDemoModels() (degradations.cpp).
set(AE_CODE_DEMO_MODELS copy delay_40ms delay_80ms delay_160ms smooth_s2 smooth_s4 smooth_s8
    noise_0.25 noise_0.50 noise_1.00 mean_face)
set(AE_NEURAL_DEMO_OUTPUTS ${AE_NEURAL_DEMO_DIR}/manifest.json
    ${AE_NEURAL_DEMO_DIR}/gt/amara_dam_conversation.npy)
foreach(m ${AE_CODE_DEMO_MODELS})
  list(APPEND AE_NEURAL_DEMO_OUTPUTS ${AE_NEURAL_DEMO_DIR}/predictions/${m}/amara_dam_conversation.npy)
endforeach()
add_custom_command(
  OUTPUT ${AE_NEURAL_DEMO_OUTPUTS}
  COMMAND ae_make_neural_demo --codes ${AE_NEURAL_DEMO_CODES}
          --avatar ../neural/amara_dam/amara_dam.json --out ${AE_NEURAL_DEMO_DIR}
  DEPENDS ae_make_neural_demo ${AE_NEURAL_DEMO_CODES}
  COMMENT "Generating the neural demo (codes, code-space degradations, manifest)"
  VERBATIM)
ae_generated_target(neural_demo_sequences neural_demo ${AE_NEURAL_DEMO_OUTPUTS})
