# Per-region landmark errors, lip closure, F1, geometry metrics, mergeable
# statistics and tables. Must not depend on render/ or landmarks/.
add_library(ae_metrics
  exact_sum.cpp
  frame_record.cpp
  geometry.cpp
  closure.cpp
  sequence_score.cpp
  summary.cpp
  table.cpp
  results_io.cpp
)
target_link_libraries(ae_metrics
  PUBLIC ae_root ae_decoder glm::glm
  PRIVATE ae_warnings nlohmann_json::nlohmann_json)
