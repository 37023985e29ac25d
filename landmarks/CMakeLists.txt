# The landmark stage: scheme, Landmarks I/O, oracle projection, the OpenCV
# image detector (Haar face + FacemarkKazemi), its trainer, Ceres refinement.
# OpenCV and Ceres stay inside these sources (PRIVATE). The anchor fit's
# k-d trees are nanoflann (header-only, Debian libnanoflann-dev).
find_package(nanoflann CONFIG REQUIRED)
add_library(ae_landmarks
  scheme.cpp
  anchors.cpp
  landmarks.cpp
  oracle.cpp
  srgb8.cpp
  cv_image.cpp
  detector.cpp
  cnn_part.cpp
  kazemi_trainer.cpp
  kazemi_model.cpp
  shape_model.cpp
  overlay.cpp
  mesh_closest_point.cpp
  anchor_fit.cpp
)
target_link_libraries(ae_landmarks
  PUBLIC ae_render ae_decoder ae_root glm::glm
  PRIVATE ae_warnings ae_assets ${OpenCV_LIBS} Ceres::ceres nlohmann_json::nlohmann_json
  nanoflann::nanoflann)
