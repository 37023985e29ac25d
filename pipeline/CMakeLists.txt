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
  scoring/on_demand_pixels.cpp
  reports/table_job.cpp
  batch/merge_job.cpp
  reports/compare_job.cpp
  batch/manifest.cpp
  batch/batch_plan.cpp
  jobs/anchor_job.cpp
  jobs/landmark_crops_job.cpp
)
target_link_libraries(ae_pipeline
  PUBLIC ae_render ae_decoder ae_assets ae_landmarks ae_metrics
  PRIVATE ae_warnings ${OpenCV_LIBS})

# CI regression commands: `check` (results.json vs a baseline, JUnit XML) and
# `compare-images` (idiff-style image comparison).
target_sources(ae_pipeline PRIVATE reports/check_job.cpp reports/junit.cpp reports/compare_images_job.cpp)
# What a landmark model was trained for (MODEL.dat.json).
target_sources(ae_pipeline PRIVATE scoring/model_provenance.cpp)
target_link_libraries(ae_pipeline PRIVATE nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)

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
