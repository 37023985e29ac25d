add_library(ae_pipeline
  avatar_info.cpp
  contact_sheet.cpp
  frame_range.cpp
  progress.cpp
  render_job.cpp
  decode_job.cpp
  sequence.cpp
  staged_output.cpp
  landmarks_job.cpp
  train_landmarks_job.cpp
  bench_landmarks_job.cpp
  score_job.cpp
  score_session.cpp
  score_items.cpp
  on_demand_pixels.cpp
  table_job.cpp
  merge_job.cpp
  compare_job.cpp
  manifest.cpp
  batch_plan.cpp
  anchor_job.cpp
  landmark_crops_job.cpp
)
target_link_libraries(ae_pipeline
  PUBLIC ae_render ae_decoder ae_assets ae_landmarks ae_metrics
  PRIVATE ae_warnings ${OpenCV_LIBS})

# CI regression commands: `check` (results.json vs a baseline, JUnit XML) and
# `compare-images` (idiff-style image comparison).
target_sources(ae_pipeline PRIVATE check_job.cpp junit.cpp compare_images_job.cpp)
# What a landmark model was trained for (MODEL.dat.json).
target_sources(ae_pipeline PRIVATE model_provenance.cpp)
target_link_libraries(ae_pipeline PRIVATE nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)

# `video` (comparison videos, encoded by the ffmpeg program) and `worst-frames`.
target_sources(ae_pipeline PRIVATE video_job.cpp worst_frames_job.cpp frame_canvas.cpp
  frame_landmarks.cpp)

# The CLI is a thin main over ae_pipeline.
add_executable(avatar-eval main.cpp)
target_link_libraries(avatar-eval PRIVATE ae_pipeline ae_warnings CLI11::CLI11)
add_dependencies(avatar-eval landmark_schemes)

# The Python module over the same library (pipeline/python/).
add_subdirectory(python)
set(AE_PYTHON_DIR ${AE_PYTHON_DIR} PARENT_SCOPE)
set(AE_PYTHON ${AE_PYTHON} PARENT_SCOPE)
