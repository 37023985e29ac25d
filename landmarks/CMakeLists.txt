# The landmark stage (scheme, oracle, OpenCV detector, Ceres refinement) is
# not written yet; the target exists so the module layout is fixed.
add_library(ae_landmarks INTERFACE)
target_link_libraries(ae_landmarks INTERFACE ae_render)
