#Tests for metrics / (see tests / CMakeLists.txt for ae_add_test).
ae_add_test(NAME metrics_exact_sum_test SOURCES exact_sum_test.cpp LIBS ae_metrics)
    ae_add_test(NAME metrics_frame_record_test SOURCES frame_record_test.cpp LIBS ae_metrics)
        ae_add_test(NAME metrics_geometry_test SOURCES geometry_test.cpp LIBS ae_metrics)
            ae_add_test(NAME metrics_closure_test SOURCES closure_test.cpp LIBS ae_metrics)
                ae_add_test(NAME metrics_summary_test SOURCES summary_test.cpp LIBS ae_metrics)
                    ae_add_test(NAME metrics_table_test SOURCES table_test.cpp LIBS ae_metrics)
# results.json with the landmark scheme's own regions (no renders).
ae_add_test(NAME metrics_results_io_test SOURCES results_io_test.cpp
  LIBS ae_metrics nlohmann_json::nlohmann_json)
# Inputs the results reader's fuzz harness (tests/fuzz/metrics/) found bugs with.
ae_add_test(NAME metrics_fuzz_regressions_test SOURCES fuzz_regressions_test.cpp
  LIBS ae_metrics LABEL fast)
