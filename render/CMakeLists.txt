add_library(ae_render
  camera.cpp
  renderer.cpp
  embree_device.cpp
  occlusion_rays.cpp
  visibility_scene.cpp
  image_io.cpp
)
target_link_libraries(ae_render
  PUBLIC ae_decoder
  PRIVATE ae_warnings embree TBB::tbb OpenImageIO::OpenImageIO OpenEXR::OpenEXR)
# The shading loops run over 16-lane structure-of-arrays packets and are
# compiled for several ISAs (see AE_KERNEL_CLONES in renderer.cpp). These flags
# let GCC vectorise them (inline sqrt without errno, if-conversion,
# `#pragma omp simd` without the OpenMP runtime) and forbid FMA contraction, so
# every clone and CameraModel (baseline ISA) compute bit-identical results.
# occlusion_rays.cpp builds the rays Renderer::Visible always built inside
# renderer.cpp: the same flags keep them bit for bit.
set_source_files_properties(renderer.cpp occlusion_rays.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-fopenmp-simd;-ffp-contract=off")
