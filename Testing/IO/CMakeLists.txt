# The RAF store in C++ (Library/Store, raf_io) and the VTK reader/writer over it:
# - rafIoTests (GoogleTest): every encoding round-trips within its bound, writer and reader
#   refuse bad input with messages naming file and entry, fuzzed stores give errors only.
# - io.cross_language (pytest, Debian's Python): stores written by Python read by C++ (rafStoreTool
#   dump) equal raf.open, and stores written by C++ (rafStoreTool encode/append) read by raf.open.
# - io.paraview (pvpython): the plugin's reader proxy opens stores as raf.open does.
# - io.paraview_layers (pvpython): depth layers through the plugin's writer and reader.
add_executable(rafIoTests
  rafIoErrorTests.cxx
  rafIoFuzzTests.cxx
  rafIoMomentTests.cxx
  rafIoRoundTripTests.cxx)
target_link_libraries(rafIoTests PRIVATE raf_io PNG::PNG GTest::gtest_main)
gtest_discover_tests(rafIoTests TEST_PREFIX "io." DISCOVERY_TIMEOUT 60)

# A command-line driver of the C++ store, so that Python tests can run it on their stores.
add_executable(rafStoreTool rafStoreTool.cxx)
target_link_libraries(rafStoreTool PRIVATE raf_io)

add_test(NAME io.cross_language
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_cross_language.py")
set_tests_properties(io.cross_language PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/Python;RAF_STORE_TOOL=$<TARGET_FILE:rafStoreTool>"
  TIMEOUT 300)

add_test(NAME io.paraview
  COMMAND "${RAF_PVPYTHON}" "${PROJECT_SOURCE_DIR}/Testing/paraview/run_pytest.py"
          "${CMAKE_CURRENT_SOURCE_DIR}/test_store_reader_paraview.py")
set_tests_properties(io.paraview PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 300)

# Depth layers through the plugin's store writer (the filter's layers in every encoding, as the
# Python writer writes them) and reader (RAF Recolor 'layered' on a store opened with it).
add_test(NAME io.paraview_layers
  COMMAND "${RAF_PVPYTHON}" "${PROJECT_SOURCE_DIR}/Testing/paraview/run_pytest.py"
          "${CMAKE_CURRENT_SOURCE_DIR}/test_layered_store_paraview.py")
set_tests_properties(io.paraview_layers PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 600)

add_test(NAME io.paraview_mpi
  COMMAND "${RAF_MPIEXEC}" -np 2 --oversubscribe "${RAF_PVBATCH}"
          "${CMAKE_CURRENT_SOURCE_DIR}/store_writer_mpi.py" "${CMAKE_CURRENT_BINARY_DIR}/mpi-out")
set_tests_properties(io.paraview_mpi PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 300
  FIXTURES_REQUIRED io_mpi_out)
add_test(NAME io.paraview_mpi.clean
  COMMAND "${CMAKE_COMMAND}" -E rm -rf "${CMAKE_CURRENT_BINARY_DIR}/mpi-out")
add_test(NAME io.paraview_mpi.prepare
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/mpi-out")
set_tests_properties(io.paraview_mpi.clean PROPERTIES FIXTURES_SETUP io_mpi_out_clean)
set_tests_properties(io.paraview_mpi.prepare PROPERTIES FIXTURES_SETUP io_mpi_out
  FIXTURES_REQUIRED io_mpi_out_clean)

# The hostile-store corpus (Testing/data/hostile) through the Python, C++ and ParaView readers:
# the same accept/refuse decision and one-line refusals naming the file (docs/format.md).
add_test(NAME io.hostile
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.py")
set_tests_properties(io.hostile PROPERTIES
  ENVIRONMENT "${RAF_TEST_ENV};RAF_STORE_TOOL=$<TARGET_FILE:rafStoreTool>;RAF_PVPYTHON=${RAF_PVPYTHON}"
  TIMEOUT 900)

# The generator on awkward inputs through real pvbatch: negative option values, --bins 1,
# pvbatch --sym refused, one-line errors.
add_test(NAME io.generator_inputs
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_generator_inputs.py")
set_tests_properties(io.generator_inputs PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 900)

# Partial writes of dead writers removed by later writers (Python and C++) and by
# `raf info --check --remove-stale`; live writers' and other hosts' left alone.
add_test(NAME io.partials
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_partials.py")
set_tests_properties(io.partials PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/Python;RAF_STORE_TOOL=$<TARGET_FILE:rafStoreTool>"
  TIMEOUT 300)

# The mutation fuzzer of the C++ store reader over the hostile corpus: a fixed number of seeded
# mutations (deterministic), refusals only, no other exception, crash or hang.
add_executable(rafStoreFuzz rafStoreFuzz.cxx)
target_link_libraries(rafStoreFuzz PRIVATE raf_io PNG::PNG)
add_test(NAME io.hostile_corpus
  COMMAND "${RAF_PYTHON}" "${PROJECT_SOURCE_DIR}/Testing/data/hostile/make_hostile.py"
          "${CMAKE_CURRENT_BINARY_DIR}/hostile-corpus")
set_tests_properties(io.hostile_corpus PROPERTIES FIXTURES_SETUP io_hostile_corpus TIMEOUT 120)
add_test(NAME io.fuzz_store_reader
  COMMAND rafStoreFuzz "${CMAKE_CURRENT_BINARY_DIR}/hostile-corpus"
          "${CMAKE_CURRENT_BINARY_DIR}/fuzz-scratch" --iterations 4000 --seed 20261215)
set_tests_properties(io.fuzz_store_reader PROPERTIES FIXTURES_REQUIRED io_hostile_corpus
  TIMEOUT 600)

# raf serve under hostile clients: bounded worker pool, timeouts, quiet disconnects.
add_test(NAME io.serve_limits
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_serve_limits.py")
set_tests_properties(io.serve_limits PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/Python"
  TIMEOUT 300)
