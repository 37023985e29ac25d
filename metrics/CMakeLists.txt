# Per-region errors and lip-closure F1 are not written yet; the target exists
# so the module layout is fixed.
add_library(ae_metrics INTERFACE)
target_link_libraries(ae_metrics INTERFACE ae_root)
