# All tests run through CTest: GoogleTest for C++, pytest for the Python package, and
# pvpython / pvbatch scripts for the plugin and the generator.

# Real volumes from public collections (never committed): the tests that read them are extra
# cases, run when this folder exists and skipped with a message naming it when it does not.
set(RAF_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
  "The shared folder holding test-data/ (real volumes; optional)")
set(RAF_PYTHON "/usr/bin/python3" CACHE FILEPATH
  "Python with numpy and pytest for the Python tests (Debian's, as pvpython uses)")
find_program(RAF_PVPYTHON pvpython REQUIRED)
find_program(RAF_PVBATCH pvbatch REQUIRED)
find_program(RAF_MPIEXEC NAMES mpiexec mpirun REQUIRED)

include(GoogleTest)

# --- the VTK-free core
add_executable(rafCoreTests
  Cxx/rafAnalyticTests.cxx
  Cxx/rafCompositeTests.cxx
  Cxx/rafDepthLayerTests.cxx
  Cxx/rafMarcherTests.cxx
  Cxx/rafMomentTests.cxx
  Cxx/rafScheduleTests.cxx
  Cxx/rafSpreadModelTests.cxx
  Cxx/rafTestVectors.cxx
  Cxx/rafValidationTests.cxx)
target_link_libraries(rafCoreTests PRIVATE raf_core GTest::gtest_main VTK::nlohmannjson)
target_compile_definitions(rafCoreTests PRIVATE
  RAF_TEST_VECTORS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data/test-vectors")
gtest_discover_tests(rafCoreTests TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)

# --- Python package (plain Python with numpy; no ParaView)
add_test(NAME python.package
  COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/python")
set_tests_properties(python.package PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/Python")

# --- the plugin in pvpython, and the generator through pvbatch / mpiexec
set(RAF_TEST_ENV
  "RAF_PLUGIN=$<TARGET_FILE:RAF>"
  "RAF_SHARED_DIR=${RAF_SHARED_DIR}"
  "RAF_PVBATCH=${RAF_PVBATCH}"
  "RAF_MPIEXEC=${RAF_MPIEXEC}"
  "PYTHONPATH=${PROJECT_SOURCE_DIR}/Python"
  "OMPI_ALLOW_RUN_AS_ROOT=1"
  "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
  "OMPI_MCA_rmaps_base_oversubscribe=1")
add_test(NAME paraview.filter
  COMMAND "${RAF_PVPYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/paraview/run_pytest.py"
          "${CMAKE_CURRENT_SOURCE_DIR}/paraview/test_filter.py")
add_test(NAME paraview.generate
  COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/paraview/test_generate.py")
add_test(NAME demo.main_job
  COMMAND "${PROJECT_SOURCE_DIR}/scripts/run-demo.sh" "${CMAKE_CURRENT_BINARY_DIR}/demo-output")
set_tests_properties(paraview.filter paraview.generate demo.main_job PROPERTIES
  ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 1200)

# --- more areas: every Testing/<area>/CMakeLists.txt adds its own tests (RAF_TEST_ENV above
# is visible there).
file(GLOB raf_test_areas LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}"
  "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach (area IN LISTS raf_test_areas)
  if (EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory("${area}")
  endif ()
endforeach ()

# --- the distributed computation under MPI, 1 to 8 processes (oversubscribed on 2 cores)
add_executable(rafMpiTests Cxx/rafMpiTests.cxx)
target_link_libraries(rafMpiTests PRIVATE raf_parallel GTest::gtest)
foreach (np RANGE 1 8)
  add_test(NAME mpi.distributed.np${np}
    COMMAND "${RAF_MPIEXEC}" -np ${np} --oversubscribe "$<TARGET_FILE:rafMpiTests>")
  set_tests_properties(mpi.distributed.np${np} PROPERTIES
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1" TIMEOUT 300)
endforeach ()

# --- the plugin in the ParaView GUI (offscreen display)
find_program(RAF_PARAVIEW paraview)
find_program(RAF_XVFB_RUN xvfb-run)
if (RAF_PARAVIEW AND RAF_XVFB_RUN)
  add_test(NAME paraview.gui_plugin
    COMMAND "${RAF_XVFB_RUN}" -a "${RAF_PARAVIEW}"
            "--script=${CMAKE_CURRENT_SOURCE_DIR}/paraview/gui_check.py" --exit)
  set_tests_properties(paraview.gui_plugin PROPERTIES
    ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 120
    PASS_REGULAR_EXPRESSION "RAF_GUI_CHECK filter-defined menu-hint")
endif ()
