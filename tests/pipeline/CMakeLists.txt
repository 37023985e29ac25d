ae_add_test(NAME pipeline_unit_test
  SOURCES frame_range_test.cpp staged_output_test.cpp sequence_test.cpp
  LIBS ae_pipeline)

# End-to-end runs of the CLI binary: exit codes, messages, no partial output.
ae_add_test(NAME cli_test SOURCES cli_test.cpp LIBS ae_pipeline)
target_compile_definitions(cli_test PRIVATE AE_CLI="$<TARGET_FILE:avatar-eval>")
add_dependencies(cli_test avatar-eval avatars demo_sequences)
