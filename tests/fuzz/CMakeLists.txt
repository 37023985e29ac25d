# libFuzzer harnesses (AE_FUZZ=ON; scripts/fuzz.sh builds and runs them).
# One harness per reader of outside data, named <module>_<reader>_fuzz; each
# has a seed corpus in tests/fuzz/corpus/<reader>/ (the reader's name without the
# module and "_fuzz"). A harness throws nothing but what the reader throws:
# ae::Error is the expected outcome for bad input and is caught; any other
# exception, crash, hang, leak or sanitizer report is a bug in the reader.

add_library(ae_fuzz_support STATIC scratch_file.cpp)
target_link_libraries(ae_fuzz_support PUBLIC ae_root PRIVATE ae_warnings)
target_compile_definitions(ae_fuzz_support PUBLIC
  AE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# ae_add_fuzzer(NAME SOURCE LIBS...)
function(ae_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ae_fuzz_support ae_warnings ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_property(GLOBAL APPEND PROPERTY AE_FUZZERS ${name})
endfunction()

ae_add_fuzzer(decoder_npy_fuzz decoder/npy_fuzz.cpp ae_decoder ae_landmarks)
ae_add_fuzzer(decoder_npz_fuzz decoder/npz_fuzz.cpp ae_decoder)
ae_add_fuzzer(decoder_csv_fuzz decoder/csv_fuzz.cpp ae_decoder)
ae_add_fuzzer(decoder_json_coeffs_fuzz decoder/json_coeffs_fuzz.cpp ae_decoder)
ae_add_fuzzer(decoder_gltf_fuzz decoder/gltf_fuzz.cpp ae_decoder)
ae_add_fuzzer(decoder_glb_fuzz decoder/glb_fuzz.cpp ae_decoder)
ae_add_fuzzer(decoder_texture_basis_fuzz decoder/texture_basis_fuzz.cpp ae_decoder ae_assets)
ae_add_fuzzer(decoder_template_mesh_fuzz decoder/template_mesh_fuzz.cpp ae_decoder)
ae_add_fuzzer(decoder_template_descriptor_fuzz decoder/template_descriptor_fuzz.cpp ae_decoder)
ae_add_fuzzer(decoder_onnx_info_fuzz decoder/onnx_info_fuzz.cpp ae_decoder)
ae_add_fuzzer(decoder_neural_descriptor_fuzz decoder/neural_descriptor_fuzz.cpp ae_decoder)
ae_add_fuzzer(landmarks_scheme_fuzz landmarks/scheme_fuzz.cpp ae_landmarks)
ae_add_fuzzer(landmarks_anchors_fuzz landmarks/anchors_fuzz.cpp ae_landmarks)
ae_add_fuzzer(landmarks_kazemi_model_fuzz landmarks/kazemi_model_fuzz.cpp ae_landmarks)
ae_add_fuzzer(landmarks_model_json_fuzz landmarks/model_json_fuzz.cpp ae_landmarks ae_pipeline)
ae_add_fuzzer(metrics_results_fuzz metrics/results_fuzz.cpp ae_metrics)
ae_add_fuzzer(metrics_vertex_sets_fuzz metrics/vertex_sets_fuzz.cpp ae_metrics)
ae_add_fuzzer(pipeline_manifest_fuzz pipeline/manifest_fuzz.cpp ae_pipeline)
ae_add_fuzzer(pipeline_score_items_fuzz pipeline/score_items_fuzz.cpp ae_pipeline)
ae_add_fuzzer(pipeline_check_metrics_fuzz pipeline/check_metrics_fuzz.cpp ae_pipeline)
ae_add_fuzzer(pipeline_tolerances_fuzz pipeline/tolerances_fuzz.cpp ae_pipeline)

get_property(fuzzers GLOBAL PROPERTY AE_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers})
