# VTK-free mathematics of ray attenuation functions: camera rays, owner boxes, trilinear sampling,
# opacity correction, binning, ray marching (RAF and ground-truth DVR), composition.
add_library(raf_core STATIC
  rafCamera.cxx
  rafCompositeSchedule.cxx
  rafDepthSlabs.cxx
  rafDepthIntervals.cxx
  rafFootprint.cxx
  rafImage.cxx
  rafClassification.cxx
  rafMinMaxGrid.cxx
  rafReconstruction.cxx
  rafRenderer.cxx
  rafScalarField.cxx
  rafScalarRange.cxx
  rafSpreadModel.cxx
  rafTransferFunction.cxx
  rafVisibilityOrder.cxx)
include(rafOptions.cmake)
target_include_directories(raf_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${raf_options_dir}")
set_target_properties(raf_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(raf_core PRIVATE -Wall -Wextra)
