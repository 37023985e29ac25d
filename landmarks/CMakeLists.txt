# The landmark stage: scheme, Landmarks I/O, oracle projection, the OpenCV
# image detector (Haar face + FacemarkKazemi), its trainer, Ceres refinement.
# OpenCV and Ceres stay inside these sources (PRIVATE).
add_library(ae_landmarks
  scheme.cpp
  anchors.cpp
  landmarks.cpp
  oracle.cpp
  srgb8.cpp
  cv_image.cpp
  detector.cpp
  kazemi_trainer.cpp
  kazemi_model.cpp
  shape_model.cpp
  overlay.cpp
)
target_link_libraries(ae_landmarks
  PUBLIC ae_render ae_decoder ae_root glm::glm
  PRIVATE ae_warnings ae_assets ${OpenCV_LIBS} Ceres::ceres nlohmann_json::nlohmann_json)
