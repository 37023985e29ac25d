# Tests for landmarks/ (see tests/CMakeLists.txt for ae_add_test). The tests
# that render built-in avatars need the `avatars` target.
ae_add_test(NAME landmarks_scheme_test SOURCES scheme_test.cpp
  LIBS ae_landmarks nlohmann_json::nlohmann_json)
ae_add_test(NAME landmarks_anchors_test SOURCES anchors_test.cpp
  LIBS ae_landmarks nlohmann_json::nlohmann_json)
ae_add_test(NAME landmarks_io_test SOURCES landmarks_io_test.cpp
  LIBS ae_landmarks nlohmann_json::nlohmann_json)
ae_add_test(NAME landmarks_oracle_test SOURCES oracle_test.cpp
  LIBS ae_landmarks ae_render_test_scenes)
ae_add_test(NAME landmarks_shape_model_test SOURCES shape_model_test.cpp LIBS ae_landmarks)
ae_add_test(NAME landmarks_detector_test SOURCES detector_test.cpp LIBS ae_landmarks)
# CNN part models: patch geometry, the description, the shipped ONNX model.
ae_add_test(NAME landmarks_cnn_part_test SOURCES cnn_part_test.cpp LIBS ae_landmarks
  ${OpenCV_LIBS})
add_dependencies(landmarks_cnn_part_test avatars landmark_model)
# Closest points on a mesh (the anchor fit's queries): the tree equals brute force.
ae_add_test(NAME landmarks_mesh_closest_point_test SOURCES mesh_closest_point_test.cpp
  LIBS ae_landmarks)
if(TARGET ae_pipeline)
  ae_add_test(NAME landmarks_job_test SOURCES landmarks_job_test.cpp
    LIBS ae_pipeline nlohmann_json::nlohmann_json)
  add_dependencies(landmarks_job_test avatars demo_sequences)
  # The issue-4 accuracy bar on the 1,002-frame held-out bench, with the
  # shipped model (the `landmark_model` target installs it).
  ae_add_test(NAME landmarks_accuracy_test SOURCES accuracy_test.cpp
    LIBS ae_pipeline LABEL slow)
  add_dependencies(landmarks_accuracy_test avatars landmark_model)
endif()
# Inputs the landmark readers' fuzz harnesses (tests/fuzz/landmarks/) found bugs with.
ae_add_test(NAME landmarks_fuzz_regressions_test SOURCES fuzz_regressions_test.cpp
  LIBS ae_landmarks LABEL fast)
