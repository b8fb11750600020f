# The RAF store without VTK (docs/format.md): writer and reader of every encoding (float32,
# png16, png8, gmm, gmm-fixed, kde), PNG planes through libpng, JSON through ParaView's bundled
# nlohmann json (header-only). Used by the VTK reader/writer (Filters/) and by the in-situ
# adaptor's Python-free path.
add_library(raf_io STATIC
  rafAtomicFiles.cxx
  rafCinemaIndex.cxx
  rafEncodings.cxx
  rafGmm.cxx
  rafJson.cxx
  rafOutputFields.cxx
  rafKde.cxx
  rafPlanes.cxx
  rafPng.cxx
  rafStoreFiles.cxx
  rafStoreLayout.cxx
  rafStoreReader.cxx
  rafStoreWriter.cxx
  rafWorkers.cxx)
target_include_directories(raf_io PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
find_package(Threads REQUIRED)
target_link_libraries(raf_io
  PUBLIC raf_core VTK::nlohmannjson
  PRIVATE PNG::PNG Threads::Threads)
target_compile_definitions(raf_io PRIVATE RAF_VERSION="${PROJECT_VERSION}")
set_target_properties(raf_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(raf_io PRIVATE -Wall -Wextra)
