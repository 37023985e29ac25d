# Tests mirror the modules: tests/<module>/<name>_test.cpp.
#
# Labels: "fast" (unit tests, seconds) runs first; "slow" (many renders,
# statistical bars) after. `ctest -L fast` runs the quick subset.
include(GoogleTest)

# ae_add_test(NAME name SOURCES a.cpp ... LIBS lib ... [LABEL fast|slow]
#             [SLOW_CASES gtest-filter])
# SLOW_CASES (a gtest filter, e.g. "Suite.CaseA:Suite.CaseB") labels those
# cases `slow` and the binary's other cases LABEL (end-to-end bar cases that
# would push the fast subset past its time budget).
function(ae_add_test)
  cmake_parse_arguments(T "" "NAME;LABEL;SLOW_CASES" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL fast)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} ae_warnings GTest::gtest GTest::gtest_main)
  target_compile_definitions(${T_NAME} PRIVATE
    AE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    AE_ASSET_DIR="${AE_ASSET_BUILD_DIR}"
    AE_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  if(T_SLOW_CASES)
    gtest_discover_tests(${T_NAME} TEST_FILTER "-${T_SLOW_CASES}"
      PROPERTIES LABELS ${T_LABEL}
      DISCOVERY_TIMEOUT 60)
    gtest_discover_tests(${T_NAME} TEST_FILTER "${T_SLOW_CASES}"
      PROPERTIES LABELS slow
      DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${T_NAME}
      PROPERTIES LABELS ${T_LABEL}
      DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(decoder)
add_subdirectory(render)
add_subdirectory(landmarks)
add_subdirectory(metrics)
add_subdirectory(assets)
add_subdirectory(pipeline)
add_subdirectory(python)
