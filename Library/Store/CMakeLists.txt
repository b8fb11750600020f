# The RAF store without VTK (docs/format.md): writer and reader of every encoding (float32,
# png16, png8, gmm, gmm-fixed, kde), PNG planes through libpng, JSON through ParaView's bundled
# nlohmann json (header-only). Used by the VTK reader/writer (Filters/) and by the in-situ
# adaptor's Python-free path.
# rafDefaultColormap.h: the points of the previews' colour map from the package's colour-map table
# (Python/raf/colormaps.json), the one place they are written.
set(raf_colormaps_json "${PROJECT_SOURCE_DIR}/Python/raf/colormaps.json")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${raf_colormaps_json}")
file(READ "${raf_colormaps_json}" raf_colormaps)
set(RAF_DEFAULT_COLORMAP "viridis")
string(JSON raf_points GET "${raf_colormaps}" maps ${RAF_DEFAULT_COLORMAP} RGBPoints)
string(REGEX REPLACE "^[ \t\r\n]*\\[|\\][ \t\r\n]*$" "" RAF_DEFAULT_COLORMAP_POINTS "${raf_points}")
set(raf_store_generated "${CMAKE_CURRENT_BINARY_DIR}/generated")
configure_file("${CMAKE_CURRENT_SOURCE_DIR}/rafDefaultColormap.h.in"
  "${raf_store_generated}/rafDefaultColormap.h" @ONLY)

add_library(raf_io STATIC
  rafAtomicFiles.cxx
  rafCinemaIndex.cxx
  rafEncodings.cxx
  rafGmm.cxx
  rafJson.cxx
  rafOutputFields.cxx
  rafKde.cxx
  rafLight.cxx
  rafPngDepth.cxx
  rafPlanes.cxx
  rafPng.cxx
  rafPreview.cxx
  rafStoreFiles.cxx
  rafStoreLayout.cxx
  rafStoreReader.cxx
  rafStoreWriter.cxx
  rafWorkers.cxx)
target_include_directories(raf_io PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${raf_store_generated}")
find_package(Threads REQUIRED)
target_link_libraries(raf_io
  PUBLIC raf_core VTK::nlohmannjson
  PRIVATE PNG::PNG Threads::Threads)
target_compile_definitions(raf_io PRIVATE RAF_VERSION="${PROJECT_VERSION}")
set_target_properties(raf_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(raf_io PRIVATE -Wall -Wextra)
