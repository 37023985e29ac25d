add_library(ae_render
  camera.cpp
  renderer.cpp
  image_io.cpp
)
target_link_libraries(ae_render
  PUBLIC ae_decoder
  PRIVATE ae_warnings embree TBB::tbb OpenImageIO::OpenImageIO OpenEXR::OpenEXR)
