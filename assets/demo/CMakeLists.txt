# Demo sequences, generated at build time into ${AE_ASSET_BUILD_DIR}/demo.
add_executable(ae_make_expression_sweep make_expression_sweep.cpp)
target_link_libraries(ae_make_expression_sweep PRIVATE ae_assets ae_decoder ae_warnings)

set(AE_SWEEP ${AE_ASSET_BUILD_DIR}/demo/expression_sweep.npy)
add_custom_command(
  OUTPUT ${AE_SWEEP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AE_ASSET_BUILD_DIR}/demo
  COMMAND ae_make_expression_sweep ${AE_SWEEP}
  DEPENDS ae_make_expression_sweep
  COMMENT "Writing the demo expression sweep")
add_custom_target(demo_sequences ALL DEPENDS ${AE_SWEEP})
