add_library(ae_pipeline
  avatar_info.cpp
  contact_sheet.cpp
  frame_range.cpp
  progress.cpp
  render_job.cpp
  sequence.cpp
  staged_output.cpp
  landmarks_job.cpp
  train_landmarks_job.cpp
  bench_landmarks_job.cpp
)
target_link_libraries(ae_pipeline
  PUBLIC ae_render ae_decoder ae_assets ae_landmarks
  PRIVATE ae_warnings ${OpenCV_LIBS})

# The CLI is a thin main over ae_pipeline.
add_executable(avatar-eval main.cpp)
target_link_libraries(avatar-eval PRIVATE ae_pipeline ae_warnings CLI11::CLI11)
