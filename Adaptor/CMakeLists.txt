# In situ: the library a simulation links (RAF::insitu, a C API), its Catalyst path (a module
# loaded at run time, so that the library itself needs neither Python nor VTK), the example
# simulation, the CMake package (find_package(RAF) from the build tree or an installation) and
# the pkg-config file raf-insitu.pc beside it (Makefile builds).

# --- libraf_insitu: C API, configuration, block checks, the native (Python-free) path
add_library(raf_insitu SHARED
  src/rafInsitu.cxx
  src/rafInsituBlock.cxx
  src/rafInsituCatalystLoader.cxx
  src/rafInsituConfig.cxx
  src/rafInsituDelivery.cxx
  src/rafInsituEntry.cxx
  src/rafInsituEntryWriter.cxx
  src/rafInsituKeys.cxx
  src/rafInsituLayout.cxx
  src/rafInsituNative.cxx
  src/rafInsituReport.cxx)
add_library(RAF::insitu ALIAS raf_insitu)
set_target_properties(raf_insitu PROPERTIES
  EXPORT_NAME insitu
  VERSION "${PROJECT_VERSION}"
  SOVERSION "${PROJECT_VERSION_MAJOR}"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  PUBLIC_HEADER "${CMAKE_CURRENT_SOURCE_DIR}/include/raf_insitu.h")
target_include_directories(raf_insitu
  PUBLIC
    "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
    "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>"
  PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(raf_insitu
  PUBLIC MPI::MPI_C
  PRIVATE raf_parallel raf_io ${CMAKE_DL_LIBS})
# The static core libraries stay inside: their symbols are not exported, so that the library
# does not clash with the RAF plugin (which holds its own copy) in a Catalyst process.
target_link_options(raf_insitu PRIVATE "LINKER:--exclude-libs,ALL")
# raf_install_relative(OUT FROM TO TO_ABSOLUTE): the path of the installed TO seen from the
# installed folder FROM (both relative to the prefix), so that a moved installation still finds
# it; TO_ABSOLUTE when either was configured as an absolute path.
function(raf_install_relative out from to to_absolute)
  if (IS_ABSOLUTE "${from}" OR IS_ABSOLUTE "${to}")
    set(${out} "${to_absolute}" PARENT_SCOPE)
  else ()
    file(RELATIVE_PATH rel "/prefix/${from}" "/prefix/${to}")
    set(${out} "${rel}" PARENT_SCOPE)
  endif ()
endfunction()

# Where an installation's pipeline script is, from the folder of the installed library (libdir
# may be lib, lib64 or lib/x86_64-linux-gnu).
raf_install_relative(RAF_INSITU_SCRIPT_FROM_LIBDIR "${CMAKE_INSTALL_LIBDIR}"
  "${CMAKE_INSTALL_DATADIR}/raf/catalyst" "${CMAKE_INSTALL_FULL_DATADIR}/raf/catalyst")
target_compile_definitions(raf_insitu PRIVATE
  RAF_INSITU_VERSION="${PROJECT_VERSION}"
  RAF_INSITU_SOURCE_SCRIPT="${PROJECT_SOURCE_DIR}/Python/catalyst/raf_pipeline.py"
  RAF_INSITU_SCRIPT_FROM_LIBDIR="${RAF_INSITU_SCRIPT_FROM_LIBDIR}")
target_compile_options(raf_insitu PRIVATE -Wall -Wextra)

# --- raf_insitu_catalyst: the Catalyst path (ParaView's legacy Catalyst + Python), dlopen'ed
add_library(raf_insitu_catalyst MODULE catalyst/rafInsituCatalyst.cxx)
set_target_properties(raf_insitu_catalyst PROPERTIES
  PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_LIBRARY_OUTPUT_DIRECTORY}"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(raf_insitu_catalyst PRIVATE
  "${CMAKE_CURRENT_SOURCE_DIR}/include" "${CMAKE_CURRENT_SOURCE_DIR}/src")
# Headers of the core only (no code of it is linked into the module).
target_include_directories(raf_insitu_catalyst PRIVATE
  "$<TARGET_PROPERTY:raf_parallel,INTERFACE_INCLUDE_DIRECTORIES>"
  "$<TARGET_PROPERTY:raf_io,INTERFACE_INCLUDE_DIRECTORIES>"
  "$<TARGET_PROPERTY:raf_core,INTERFACE_INCLUDE_DIRECTORIES>")
target_link_libraries(raf_insitu_catalyst PRIVATE
  ParaView::Catalyst ParaView::PythonCatalyst VTK::CommonCore VTK::CommonDataModel
  VTK::ParallelMPI VTK::Python VTK::PythonInterpreter VTK::nlohmannjson MPI::MPI_C
  Python3::Python)
target_compile_options(raf_insitu_catalyst PRIVATE -Wall -Wextra)
add_dependencies(raf_insitu raf_insitu_catalyst)

# --- the example simulation
add_subdirectory(examples)

# --- the CMake package: RAF::insitu for find_package(RAF)
include(CMakePackageConfigHelpers)
set(RAF_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/RAF")
install(TARGETS raf_insitu EXPORT RAFTargets
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
  PUBLIC_HEADER DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(TARGETS raf_insitu_catalyst LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES include/raf_insitu.f90 DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

# --- what mode catalyst runs on in an installation, without PYTHONPATH or RAF_PLUGIN:
# <prefix>/share/raf/catalyst/   the pipeline script and its support module (the library finds
#                                the script there, beside its own lib/)
# <prefix>/share/raf/python/raf/ the raf package (the support module puts share/raf/python on
#                                sys.path), with install_layout.json naming the plugin
#                                (<libdir>/paraview-plugins/RAF/RAF.so) relative to itself
set(RAF_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/raf/python")
install(FILES
  "${PROJECT_SOURCE_DIR}/Python/catalyst/raf_pipeline.py"
  "${PROJECT_SOURCE_DIR}/Python/catalyst/raf_catalyst_support.py"
  DESTINATION "${CMAKE_INSTALL_DATADIR}/raf/catalyst")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/Python/raf" DESTINATION "${RAF_PYTHON_INSTALL_DIR}"
  FILES_MATCHING PATTERN "*.py" PATTERN "*.json"
  PATTERN "__pycache__" EXCLUDE)
# The plugin seen from the installed package; its folder is the one paraview_plugin_build
# installs it to (the top CMakeLists.txt).
raf_install_relative(RAF_INSTALLED_PLUGIN "${RAF_PYTHON_INSTALL_DIR}/raf"
  "${CMAKE_INSTALL_LIBDIR}/paraview-plugins/RAF/RAF.so"
  "${CMAKE_INSTALL_FULL_LIBDIR}/paraview-plugins/RAF/RAF.so")
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/install_layout.json"
  "{\"plugin\": \"${RAF_INSTALLED_PLUGIN}\"}\n")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/install_layout.json"
  DESTINATION "${RAF_PYTHON_INSTALL_DIR}/raf")
install(EXPORT RAFTargets NAMESPACE RAF:: DESTINATION "${RAF_CMAKE_INSTALL_DIR}")
export(EXPORT RAFTargets NAMESPACE RAF:: FILE "${PROJECT_BINARY_DIR}/RAFTargets.cmake")
configure_package_config_file(RAFConfig.cmake.in "${PROJECT_BINARY_DIR}/RAFConfig.cmake"
  INSTALL_DESTINATION "${RAF_CMAKE_INSTALL_DIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/RAFConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/RAFConfig.cmake" "${PROJECT_BINARY_DIR}/RAFConfigVersion.cmake"
  DESTINATION "${RAF_CMAKE_INSTALL_DIR}")

# --- the pkg-config file: raf-insitu.pc, installed beside the CMake package (lib/pkgconfig).
# Paths are relative to ${prefix} where the install directories are, so that a moved
# installation still works with PKG_CONFIG_PATH; MPI's flags are the ones FindMPI found.
foreach (kind IN ITEMS LIBDIR INCLUDEDIR)
  if (IS_ABSOLUTE "${CMAKE_INSTALL_${kind}}")
    set(RAF_PC_${kind} "${CMAKE_INSTALL_${kind}}")
  else ()
    set(RAF_PC_${kind} "\${prefix}/${CMAKE_INSTALL_${kind}}")
  endif ()
endforeach ()
if (IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(RAF_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else ()
  # pkgconfig sits in <prefix>/<libdir>/pkgconfig: climb back as many levels as libdir has.
  string(REGEX REPLACE "[^/]+" ".." RAF_PC_UP "${CMAKE_INSTALL_LIBDIR}")
  set(RAF_PC_PREFIX "\${pcfiledir}/../${RAF_PC_UP}")
endif ()
set(RAF_PC_MPI_CFLAGS "")
foreach (dir IN LISTS MPI_C_INCLUDE_DIRS)
  string(APPEND RAF_PC_MPI_CFLAGS " -I${dir}")
endforeach ()
foreach (opt IN LISTS MPI_C_COMPILE_OPTIONS)
  string(APPEND RAF_PC_MPI_CFLAGS " ${opt}")
endforeach ()
foreach (def IN LISTS MPI_C_COMPILE_DEFINITIONS)
  string(APPEND RAF_PC_MPI_CFLAGS " -D${def}")
endforeach ()
set(RAF_PC_MPI_LIBS "")
foreach (lib IN LISTS MPI_C_LIBRARIES)
  # /path/libmpi.so as -L/path -lmpi; anything else (flags, plain names) as it is
  if (lib MATCHES "^(.*)/lib([^/]+)\\.(so|a|dylib)(\\.[0-9.]+)?$")
    string(APPEND RAF_PC_MPI_LIBS " -L${CMAKE_MATCH_1} -l${CMAKE_MATCH_2}")
  else ()
    string(APPEND RAF_PC_MPI_LIBS " ${lib}")
  endif ()
endforeach ()
configure_file(raf-insitu.pc.in "${PROJECT_BINARY_DIR}/raf-insitu.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/raf-insitu.pc"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
