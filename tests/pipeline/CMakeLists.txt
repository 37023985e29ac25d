ae_add_test(NAME pipeline_unit_test
  SOURCES frame_range_test.cpp staged_output_test.cpp sequence_test.cpp batch_progress_test.cpp
  LIBS ae_pipeline)

# End-to-end runs of the CLI binary: exit codes, messages, no partial output.
ae_add_test(NAME cli_test SOURCES cli_test.cpp LIBS ae_pipeline)
target_compile_definitions(cli_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(cli_test avatar-eval avatars demo_sequences neural_avatar)

# `check` and `compare-images`: library tests plus runs of the binary (exit codes).
ae_add_test(NAME check_test SOURCES check_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json)
target_compile_definitions(check_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(check_test avatar-eval)
ae_add_test(NAME compare_images_test SOURCES compare_images_test.cpp
  LIBS ae_pipeline OpenImageIO::OpenImageIO)
target_compile_definitions(compare_images_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(compare_images_test avatar-eval)

# `score`, `merge`, `table` on short ranges of the demo sweep (oracle mostly).
ae_add_test(NAME score_test SOURCES score_test.cpp LIBS ae_pipeline ae_metrics
  SLOW_CASES "ScoreJob.ResultsDoNotDependOnTheThreadCount")
add_dependencies(score_test avatars demo_sequences landmark_model)

# ScoreSession: many items in one process, byte-identical to fresh jobs.
ae_add_test(NAME score_session_test SOURCES score_session_test.cpp LIBS ae_pipeline
  SLOW_CASES "ScoreSession.ItemsAreByteIdenticalToFreshJobsWithTheImageDetector")
add_dependencies(score_session_test avatars demo_sequences landmark_model)

# `score --items`: one process, many items, each as its own `score` run.
ae_add_test(NAME score_items_test SOURCES score_items_test.cpp LIBS ae_pipeline)
add_dependencies(score_items_test avatars demo_sequences landmark_model)

# On-demand pixels: the detector's landmarks equal the full render's, bit for bit.
ae_add_test(NAME on_demand_test SOURCES on_demand_test.cpp LIBS ae_pipeline)
add_dependencies(on_demand_test avatars demo_sequences landmark_model)
ae_add_test(NAME tracking_test SOURCES tracking_test.cpp LIBS ae_pipeline
  SLOW_CASES "Tracking.KeepsTheDetectorsAccuracyOnRealAndRandomMotion")
add_dependencies(tracking_test avatars demo_sequences landmark_model)

# `landmark-crops`: the CNN stages' training patches on a few renders.
ae_add_test(NAME landmark_crops_test SOURCES landmark_crops_test.cpp LIBS ae_pipeline)
add_dependencies(landmark_crops_test avatars landmark_model)

# The issue-5 bar on the demo test set (both detectors, ~8k renders): slow.
ae_add_test(NAME score_bar_test SOURCES score_bar_test.cpp LIBS ae_pipeline ae_metrics LABEL slow)
add_dependencies(score_bar_test avatars demo_sequences landmark_model neural_avatar
  neural_demo_sequences)

# `video` (ffprobe facts, PSNR of decoded frames vs renders, errors) and
# `worst-frames` (the gallery's choice and size).
ae_add_test(NAME video_test SOURCES video_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json)
target_compile_definitions(video_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(video_test avatar-eval avatars demo_sequences landmark_model)

# Benchmark (not a test): `score` frames/s with the GT cached, per stage.
add_executable(score_benchmark score_benchmark.cpp bare_kernel.cpp)
target_link_libraries(score_benchmark PRIVATE ae_pipeline ae_warnings)
target_compile_definitions(score_benchmark PRIVATE
  AE_ASSET_DIR="${AE_ASSET_BUILD_DIR}" AE_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
add_dependencies(score_benchmark avatars demo_sequences landmark_model)

# Benchmark (not a test): a neural avatar's decode speed beside the stages of
# `score` (needs /usr/bin/python3 with onnx to write its decoder).
add_executable(neural_benchmark neural_benchmark.cpp)
target_link_libraries(neural_benchmark PRIVATE ae_pipeline ae_decoder ae_warnings
  nlohmann_json::nlohmann_json)
target_compile_definitions(neural_benchmark PRIVATE AE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AE_ASSET_DIR="${AE_ASSET_BUILD_DIR}" AE_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
add_dependencies(neural_benchmark avatars landmark_model neural_avatar neural_demo_sequences)

# CI gate and the CI recipes (docs/ci/): the shell steps of the GitHub and
# GitLab YAML files score the demo window and check it against the committed
# baseline; a prediction degraded on purpose must fail, named first.
add_test(NAME ci_recipe_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ci_recipe_test.sh ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/ci_recipe)
set_tests_properties(ci_recipe_test PROPERTIES LABELS slow TIMEOUT 1800 COST 240)

# The batch manifest and `avatar-eval plan` (small temp manifests, no renders).
ae_add_test(NAME manifest_test SOURCES manifest_test.cpp LIBS ae_pipeline)

# Batch scoring with Makefile.eval on a reduced demo manifest: tables, a
# killed run re-run to the same bytes, and a no-op third run.
add_test(NAME batch_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.sh $<TARGET_FILE:avatar-eval>
          ${PROJECT_SOURCE_DIR}/Makefile.eval ${AE_ASSET_BUILD_DIR}/demo/manifest.json
          ${CMAKE_CURRENT_BINARY_DIR}/tmp/batch)
set_tests_properties(batch_test PROPERTIES LABELS slow TIMEOUT 1500)

# Faults (issue 16): full file system, read-only folder, an input gone
# mid-batch, and 100 SIGKILLs at random points of score, render and a make
# batch (70/10/20), each re-run byte-identical (the mounts need root; skipped, and said,
# without).
add_test(NAME faults_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults_test.sh $<TARGET_FILE:avatar-eval>
          ${PROJECT_SOURCE_DIR}/Makefile.eval ${AE_ASSET_BUILD_DIR}/demo/manifest.json
          ${CMAKE_CURRENT_BINARY_DIR}/tmp/faults)
# COST: the longest slow tests start first, so that ctest -j2 does not end
# with one of them running alone (about 500 s and 240 s on 2 cores).
set_tests_properties(faults_test PROPERTIES LABELS slow TIMEOUT 1500 COST 500)

# Makefile.eval `slurm` on a single-node Slurm cluster the test starts
# (munge, slurmctld, slurmd): byte-identical to the local run, also after a
# cancelled array task and a re-submission. Skipped (77) where it cannot run.
add_test(NAME slurm_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:avatar-eval>
          ${PROJECT_SOURCE_DIR}/Makefile.eval ${AE_ASSET_BUILD_DIR}/demo/manifest.json
          ${CMAKE_CURRENT_BINARY_DIR}/tmp/slurm)
set_tests_properties(slurm_test PROPERTIES LABELS slow TIMEOUT 1500 SKIP_RETURN_CODE 77
  RUN_SERIAL FALSE)

# `score`, `table`, `merge`, `compare` through the binary: exit codes, messages.
ae_add_test(NAME score_cli_test SOURCES score_cli_test.cpp LIBS ae_pipeline)
target_compile_definitions(score_cli_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(score_cli_test avatar-eval avatars demo_sequences)

# Coefficient files with names and rates through the binary (NumPy / Python
# written files): mappings, the same motion in every format, errors.
# The issue-11 bar cases (the same motion in every format, names both ways)
# score several sequences each: slow label.
ae_add_test(NAME coefficient_files_test SOURCES coefficient_files_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json
  SLOW_CASES "CoefficientFilesCli.SameMotionScoresAlikeInEveryFormat:CoefficientFilesCli.NamesMapBothWaysWhenScoring")
target_compile_definitions(coefficient_files_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(coefficient_files_test avatar-eval avatars)

# Users' own files through `landmarks`, `video`, `worst-frames` and a batch
# manifest (NumPy / Python written files; Makefile.eval on a short window).
ae_add_test(NAME user_files_cli_test SOURCES user_files_cli_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json
  SLOW_CASES "UserFilesCli.VideoReadsEveryFormatAtItsOwnRate:UserFilesCli.ManifestWithACsvPredictionAndAnNpzGtPlansAndScores:UserFilesCli.LandmarksTakeTheFlagsOfScore")
target_compile_definitions(user_files_cli_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(user_files_cli_test avatar-eval avatars)

# Landmark anchors for any avatar: a gltfpack-written, extras-stripped avatar
# with _L/_R names and a sidecar scored end to end with the oracle and a
# detector trained for it (the issue-12 bar; slow: it fits the fast budget no
# longer).
ae_add_test(NAME any_avatar_test SOURCES any_avatar_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json
  LABEL slow)
target_compile_definitions(any_avatar_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(any_avatar_test avatar-eval avatars)

# Vertex sets from a sidecar or derived from the anchors (metrics/geometry.h).
ae_add_test(NAME vertex_sets_test SOURCES vertex_sets_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json)
add_dependencies(vertex_sets_test avatars)

# The vertex-model path (issue 12 bar): amara's decoded vertices on an OBJ
# template (ours and NumPy's) score the same oracle metrics as the glTF, and
# LVE equals NumPy's CodeTalker computation.
# The bar's few dozen frames take ~20 s: slow label; a 4-frame run of the
# same checks stays in the fast subset.
ae_add_test(NAME vertex_model_test SOURCES vertex_model_test.cpp
  LIBS ae_pipeline ae_metrics nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO
  SLOW_CASES "VertexModel.DecodedVerticesOnAnObjTemplateScoreAsTheGltf:VertexModel.FewFramesOnAnObjTemplateScoreAsTheGltf")
target_compile_definitions(vertex_model_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(vertex_model_test avatar-eval avatars demo_sequences)

# `anchor` (issue 12 bar): amara simplified by gltfpack, scaled x100 and
# rotated 20 degrees, anchored from amara; errors leave no output. The bar
# case fits a full head (slow label).
ae_add_test(NAME anchor_test SOURCES anchor_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json
  SLOW_CASES "AnchorBar.*")
target_compile_definitions(anchor_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(anchor_test avatar-eval avatars)

# What a landmark model was trained for, and the refusal of a model made for
# other avatars.
ae_add_test(NAME model_provenance_test SOURCES model_provenance_test.cpp LIBS ae_pipeline)
add_dependencies(model_provenance_test avatars landmark_model neural_avatar)

# Metrics per the landmark scheme's own regions: tables, merge and compare
# on synthetic results (no renders); then a scheme splitting avatar-eval-100
# (brow_l, brow_r, eye_l, ...) with a sidecar for amara through every stage.
# The cases scoring through the binary load the avatar several times: slow.
ae_add_test(NAME scheme_regions_test SOURCES scheme_regions_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json)
ae_add_test(NAME scheme_regions_cli_test SOURCES scheme_regions_cli_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json
  SLOW_CASES "SchemeRegionsCli.*")
target_compile_definitions(scheme_regions_cli_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(scheme_regions_cli_test avatar-eval avatars demo_sequences)

# A neural avatar (an ONNX decoder written by python3-onnx) through the CLI.
# CLI end to end (seconds per case): slow, to keep the fast subset in budget.
ae_add_test(NAME neural_avatar_cli_test SOURCES neural_avatar_cli_test.cpp
  LIBS ae_decoder nlohmann_json::nlohmann_json LABEL slow)
target_compile_definitions(neural_avatar_cli_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(neural_avatar_cli_test avatar-eval avatars demo_sequences landmark_model)

# `avatar-eval decode` (vertices and texels as .npy).
ae_add_test(NAME decode_cli_test SOURCES decode_cli_test.cpp LIBS ae_decoder LABEL slow)
target_compile_definitions(decode_cli_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(decode_cli_test avatar-eval avatars demo_sequences)

# `check` comparability (issue 17): every category on the demo baseline,
# folders, verdicts; real runs of another window/GT/avatar/model (slow).
ae_add_test(NAME check_comparability_test SOURCES check_comparability_test.cpp
  LIBS ae_pipeline nlohmann_json::nlohmann_json
  SLOW_CASES "CheckRealRuns.*")
target_compile_definitions(check_comparability_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(check_comparability_test avatar-eval avatars demo_sequences landmark_model)
# Inputs the pipeline readers' fuzz harnesses (tests/fuzz/pipeline/) found bugs with.
ae_add_test(NAME pipeline_fuzz_regressions_test SOURCES fuzz_regressions_test.cpp
  LIBS ae_pipeline LABEL fast)
