# In situ (issue 6): the C API, the example simulation, the native and Catalyst paths, the
# Catalyst script under ParaView's own drivers, and the stores against offline pvbatch ones.
add_executable(insitu_errors insitu_errors.c)
set_target_properties(insitu_errors PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(insitu_errors PRIVATE RAF::insitu MPI::MPI_C)

set(RAF_INSITU_TEST_DIR "${CMAKE_CURRENT_BINARY_DIR}/work")
file(MAKE_DIRECTORY "${RAF_INSITU_TEST_DIR}")
add_test(NAME insitu.c_api_errors
  COMMAND "${RAF_MPIEXEC}" -np 3 --oversubscribe "$<TARGET_FILE:insitu_errors>" "${RAF_INSITU_TEST_DIR}")
set_tests_properties(insitu.c_api_errors PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 120)

# The pytest file drives the example simulation (both paths), ParaView's miniapps, pvbatch
# (offline stores) and cmake (find_package) as subprocesses.
set(RAF_INSITU_ENV ${RAF_TEST_ENV}
  "RAF_GRAY_SCOTT=$<TARGET_FILE:gray_scott>"
  "RAF_DIR=${PROJECT_BINARY_DIR}"
  "RAF_DEMO=${PROJECT_SOURCE_DIR}/Adaptor/run-insitu-demo.sh"
  "RAF_DEMO_BUILD=${PROJECT_BINARY_DIR}")
foreach (pair IN ITEMS
    "offline_equal_1_to_8_ranks|test_insitu_store_equals_offline_store"
    "native_and_catalyst_agree|test_catalyst_and_native_paths_write_the_same_store"
    "z_fastest_layout|test_z_fastest_block_writes_the_store_of_the_x_fastest_one"
    "paraview_miniapps|wavelet_miniapp or filedriver_miniapp or refuses_a_bad"
    "catalyst_initialize_checks|test_catalyst_path_fails_at_initialize"
    "catalyst_step_failures|test_catalyst_step_failures_are_agreed"
    "steering_kill|test_store_is_readable_while_running"
    "find_package|test_find_package"
    "pkg_config_makefile|test_pkg_config_makefile_consumer"
    "report_rows|test_report_rows_only_for_what_was_measured"
    "demo|test_insitu_demo_script"
    "default_encoding|test_default_encoding_of_the_generator_and_the_insitu_config")
  string(REPLACE "|" ";" parts "${pair}")
  list(GET parts 0 name)
  list(GET parts 1 selection)
  add_test(NAME insitu.${name}
    COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider -x
            "${CMAKE_CURRENT_SOURCE_DIR}/test_insitu.py" -k "${selection}")
  set_tests_properties(insitu.${name} PROPERTIES ENVIRONMENT "${RAF_INSITU_ENV}" TIMEOUT 600)
endforeach ()

# An installation (a temporary prefix, then moved) runs mode catalyst on its own: no PYTHONPATH,
# no RAF_PLUGIN, from another working directory (issue 12).
add_test(NAME insitu.installed_catalyst
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider -x
          "${CMAKE_CURRENT_SOURCE_DIR}/test_installed.py")
set_tests_properties(insitu.installed_catalyst PROPERTIES ENVIRONMENT "${RAF_INSITU_ENV}"
  TIMEOUT 600)

# Fortran (optional): the bind(C) module Adaptor/include/raf_insitu.f90, when a gfortran exists.
include(CheckLanguage)
if (NOT CMAKE_Fortran_COMPILER)
  find_program(RAF_GFORTRAN NAMES gfortran gfortran-14 gfortran-13 gfortran-12)
  if (RAF_GFORTRAN)
    set(CMAKE_Fortran_COMPILER "${RAF_GFORTRAN}")
  endif ()
endif ()
check_language(Fortran)
if (CMAKE_Fortran_COMPILER)
  enable_language(Fortran)
  find_package(MPI COMPONENTS Fortran)
endif ()
if (CMAKE_Fortran_COMPILER AND TARGET MPI::MPI_Fortran)
  add_executable(insitu_fortran_example
    "${PROJECT_SOURCE_DIR}/Adaptor/include/raf_insitu.f90" fortran_example.f90)
  set_target_properties(insitu_fortran_example PROPERTIES
    Fortran_MODULE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/fortran_modules")
  target_link_libraries(insitu_fortran_example PRIVATE RAF::insitu MPI::MPI_Fortran)
  add_test(NAME insitu.fortran
    COMMAND "${RAF_MPIEXEC}" -np 2 --oversubscribe "$<TARGET_FILE:insitu_fortran_example>"
            "${RAF_INSITU_TEST_DIR}/fortran.raf")
  set_tests_properties(insitu.fortran PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 120
    FIXTURES_SETUP insitu_fortran_store)
  add_test(NAME insitu.fortran_z_fastest
    COMMAND "${RAF_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/check_fortran_store.py"
            "${RAF_INSITU_TEST_DIR}/fortran.raf")
  set_tests_properties(insitu.fortran_z_fastest PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}"
    TIMEOUT 60 FIXTURES_REQUIRED insitu_fortran_store)
else ()
  message(STATUS "RAF: no Fortran compiler with MPI; the Fortran interface test is skipped")
endif ()
