add_library(ae_pipeline
  jobs/avatar_info.cpp
  reports/contact_sheet.cpp
  io/frame_range.cpp
  io/progress.cpp
  jobs/render_job.cpp
  jobs/decode_job.cpp
  io/sequence.cpp
  io/staged_output.cpp
  jobs/landmarks_job.cpp
  jobs/train_landmarks_job.cpp
  jobs/bench_landmarks_job.cpp
  scoring/score_job.cpp
  scoring/score_session.cpp
  scoring/score_items.cpp
  scoring/score_command.cpp
  scoring/on_demand_pixels.cpp
  reports/table_job.cpp
  batch/merge_job.cpp
  reports/compare_job.cpp
  batch/manifest.cpp
  batch/batch_plan.cpp
  batch/batch_progress.cpp
  jobs/anchor_job.cpp
  jobs/landmark_crops_job.cpp
)
# The commit the build is made from (pipeline/io/version.h), refreshed on
# every build, rewritten only when it changes.
set(AE_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(ae_commit_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${AE_GENERATED_DIR}/ae_commit.h
          -P ${PROJECT_SOURCE_DIR}/scripts/cmake/write_commit.cmake
  BYPRODUCTS ${AE_GENERATED_DIR}/ae_commit.h
  COMMENT "" VERBATIM)
target_sources(ae_pipeline PRIVATE io/version.cpp)
set_source_files_properties(io/version.cpp PROPERTIES OBJECT_DEPENDS ${AE_GENERATED_DIR}/ae_commit.h)
target_include_directories(ae_pipeline PRIVATE ${AE_GENERATED_DIR})
add_dependencies(ae_pipeline ae_commit_header)
target_link_libraries(ae_pipeline
  PUBLIC ae_render ae_decoder ae_assets ae_landmarks ae_metrics
  PRIVATE ae_warnings ${OpenCV_LIBS})

# CI regression commands: `check` (results.json vs a baseline, JUnit XML) and
# `compare-images` (idiff-style image comparison).
target_sources(ae_pipeline PRIVATE reports/check/check_job.cpp reports/check/junit.cpp reports/check/comparability.cpp reports/check/verdict.cpp reports/compare_images_job.cpp)
# What a landmark model was trained for (MODEL.dat.json).
target_sources(ae_pipeline PRIVATE scoring/model_provenance.cpp)
target_link_libraries(ae_pipeline PRIVATE nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
# JUnit XML is written with libxml2 (reports/check/junit.cpp).
find_package(LibXml2 REQUIRED)
target_link_libraries(ae_pipeline PRIVATE LibXml2::LibXml2)

# `video` (comparison videos, encoded by the ffmpeg program) and `worst-frames`.
target_sources(ae_pipeline PRIVATE reports/video_job.cpp reports/worst_frames_job.cpp reports/frame_canvas.cpp
  scoring/frame_landmarks.cpp)

# The CLI is a thin main over ae_pipeline.
add_executable(avatar-eval cli/main.cpp)
target_link_libraries(avatar-eval PRIVATE ae_pipeline ae_warnings CLI11::CLI11)
add_dependencies(avatar-eval landmark_schemes)

# The Python module over the same library (pipeline/python/).
add_subdirectory(python)
set(AE_PYTHON_DIR ${AE_PYTHON_DIR} PARENT_SCOPE)
set(AE_PYTHON ${AE_PYTHON} PARENT_SCOPE)
