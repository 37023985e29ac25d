add_library(ae_pipeline
  avatar_info.cpp
  frame_range.cpp
  progress.cpp
  render_job.cpp
  sequence.cpp
  staged_output.cpp
)
target_link_libraries(ae_pipeline
  PUBLIC ae_render ae_decoder ae_assets
  PRIVATE ae_warnings)

# The CLI is a thin main over ae_pipeline.
add_executable(avatar-eval main.cpp)
target_link_libraries(avatar-eval PRIVATE ae_pipeline ae_warnings CLI11::CLI11)
