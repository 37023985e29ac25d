# Tests for assets/ (see tests/CMakeLists.txt for ae_add_test).
ae_add_test(NAME assets_library_test SOURCES assets_library_test.cpp LIBS ae_assets)
add_dependencies(assets_library_test avatars)

# The expression distributions (plausible, random, realistic) and the
# realistic model against issue 18's capture statistics.
ae_add_test(NAME expression_distribution_test SOURCES expression_distribution_test.cpp
  LIBS ae_assets)
ae_add_test(NAME realistic_expressions_test SOURCES realistic_expressions_test.cpp LIBS ae_assets)

ae_add_test(NAME builtin_avatar_test SOURCES builtin_avatar_test.cpp
  LIBS ae_assets ae_render nlohmann_json::nlohmann_json)
add_dependencies(builtin_avatar_test avatars)

ae_add_test(NAME avatar_generator_test SOURCES generator_test.cpp LIBS ae_root)
target_compile_definitions(avatar_generator_test PRIVATE AE_GENERATOR="$<TARGET_FILE:ae_make_avatars>")
add_dependencies(avatar_generator_test avatars)

ae_add_test(NAME haar_face_test SOURCES haar_face_test.cpp
  LIBS ae_assets ae_render ${OpenCV_LIBS} nlohmann_json::nlohmann_json LABEL slow)
add_dependencies(haar_face_test avatars)

# Demo data (assets/demo).
ae_add_test(NAME demo_degradations_test SOURCES demo_degradations_test.cpp LIBS ae_demo_data)

ae_add_test(NAME demo_speech_test SOURCES demo_speech_test.cpp LIBS ae_demo_data)
ae_add_test(NAME demo_speech_rand_test SOURCES demo_speech_rand_test.cpp LIBS ae_demo_data)

ae_add_test(NAME demo_data_test SOURCES demo_data_test.cpp
  LIBS ae_assets ae_decoder nlohmann_json::nlohmann_json)
add_dependencies(demo_data_test demo_sequences)

ae_add_test(NAME demo_generator_test SOURCES demo_generator_test.cpp LIBS ae_root)
target_compile_definitions(demo_generator_test PRIVATE AE_DEMO_GENERATOR="$<TARGET_FILE:ae_make_demo>")
add_dependencies(demo_generator_test ae_make_demo)

# Issue-10 bar: two fresh generations in different folders and environments
# are byte-identical to each other and to assets/generated.sha256.
add_test(NAME reproducible_generation_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reproducible_generation_test.sh ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/reproducible_generation)
set_tests_properties(reproducible_generation_test PROPERTIES LABELS slow TIMEOUT 900)

# The build's hash check itself (a changed file gives one clear line).
add_test(NAME verify_generated_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/verify_generated_test.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/tmp/verify_generated)
set_tests_properties(verify_generated_test PROPERTIES LABELS fast)

# Issue-18 lip contact bar: signed lip gaps on the decoded built-in avatars
# (box corners and sweeps fast, ~4 s; the random draws slow, ~35 s).
ae_add_test(NAME lip_contact_bar_test SOURCES lip_contact_bar_test.cpp LIBS ae_assets ae_decoder
  SLOW_CASES "*QuietRandomSeal*:*NoCombinationCrosses*")
add_dependencies(lip_contact_bar_test avatars)

# The neural demo avatar as installed: name, template, and the committed
# decoder on the committed demo codes against amara's meshes.
ae_add_test(NAME neural_demo_avatar_test SOURCES neural_demo_avatar_test.cpp LIBS ae_assets)
add_dependencies(neural_demo_avatar_test avatars demo_sequences neural_avatar)
