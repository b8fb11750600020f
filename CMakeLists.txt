cmake_minimum_required(VERSION 3.16)
project(RAF VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

# Debian's ParaView 5.11 with its own bundled VTK 9.2. The COMPONENTS form of find_package fails
# with Debian's packaging, so the whole package is found and the targets are named directly.
find_package(ParaView REQUIRED)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PNG REQUIRED)
find_package(GTest REQUIRED)

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(BUILD_SHARED_LIBS ON)

# Only the MPI C API is used: keep the C++ bindings (and their link-time symbols) out.
add_compile_definitions(OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)

option(RAF_BUILD_TESTING "Build the test programs and register the test suite with CTest" ON)
option(RAF_BUILD_BENCHMARKS "Build the benchmark programs of Benchmarks/" ON)
if (RAF_BUILD_TESTING)
  enable_testing()
endif ()

# The VTK-free C++ libraries (Library/): the numerical core (raf_core), the distributed
# computation over MPI (raf_parallel) and the RAF store (raf_io). The VTK module, the adaptor and
# unit tests all build on them.
add_subdirectory(Library/Core)
add_subdirectory(Library/Parallel)
add_subdirectory(Library/Store)

# The sanitizer build of CI: only the libraries above and their GoogleTest programs.
option(RAF_LIBRARIES_ONLY
  "Build only the VTK-free libraries and their GoogleTest programs (CI's sanitizer build)" OFF)
if (RAF_LIBRARIES_ONLY)
  include(Testing/libraries-only.cmake)
  return()
endif ()

# The plugin builds the RAF::Filters VTK module (Filters/vtk.module) and its proxies.
paraview_plugin_scan(
  PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
  PROVIDES_PLUGINS raf_plugins
  ENABLE_BY_DEFAULT ON)
paraview_plugin_build(
  RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "paraview-plugins"
  PLUGINS ${raf_plugins})

# In situ: the adaptor library RAF::insitu (C API), its Catalyst path and the example simulation.
add_subdirectory(Adaptor)

if (RAF_BUILD_BENCHMARKS)
  add_subdirectory(Benchmarks/common)
  add_subdirectory(Benchmarks/compositing)
  add_subdirectory(Benchmarks/peers)
  add_subdirectory(Benchmarks/insitu)
endif ()
if (RAF_BUILD_TESTING)
  add_subdirectory(Testing)
endif ()
