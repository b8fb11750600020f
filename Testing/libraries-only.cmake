# RAF_LIBRARIES_ONLY: the VTK-free libraries (raf_core, raf_parallel, raf_io) and their
# GoogleTest programs, nothing of ParaView but the header-only JSON library. CI builds this with
# AddressSanitizer and UndefinedBehaviorSanitizer (.ci/run) and runs every test it registers:
#   asan.core.*, asan.io.*   the GoogleTest programs
#   asan.mpi.np2             the distributed computation on 2 processes
#   asan.fuzz_store_reader   the mutation fuzzer over the hostile corpus
enable_testing()
include(GoogleTest)
set(raf_testing "${PROJECT_SOURCE_DIR}/Testing")
set(RAF_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with numpy (makes the hostile corpus)")
find_program(RAF_MPIEXEC NAMES mpiexec mpirun REQUIRED)
# Leak checking stays on except under MPI, whose library keeps its allocations to the end.
set(raf_asan "ASAN_OPTIONS=abort_on_error=0:detect_stack_use_after_return=1"
  "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

add_executable(rafCoreTests
  ${raf_testing}/Cxx/rafAnalyticTests.cxx
  ${raf_testing}/Cxx/rafCompositeTests.cxx
  ${raf_testing}/Cxx/rafScheduleTests.cxx
  ${raf_testing}/Cxx/rafTestVectors.cxx
  ${raf_testing}/Cxx/rafValidationTests.cxx)
target_link_libraries(rafCoreTests PRIVATE raf_core GTest::gtest_main VTK::nlohmannjson)
target_compile_definitions(rafCoreTests PRIVATE
  RAF_TEST_VECTORS_DIR="${raf_testing}/data/test-vectors")
gtest_discover_tests(rafCoreTests TEST_PREFIX "asan.core." DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "${raf_asan}")

add_executable(rafIoTests
  ${raf_testing}/IO/rafIoErrorTests.cxx
  ${raf_testing}/IO/rafIoFuzzTests.cxx
  ${raf_testing}/IO/rafIoRoundTripTests.cxx)
target_link_libraries(rafIoTests PRIVATE raf_io PNG::PNG GTest::gtest_main)
gtest_discover_tests(rafIoTests TEST_PREFIX "asan.io." DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "${raf_asan}")

add_executable(rafMpiTests ${raf_testing}/Cxx/rafMpiTests.cxx)
target_link_libraries(rafMpiTests PRIVATE raf_parallel GTest::gtest)
add_test(NAME asan.mpi.np2
  COMMAND "${RAF_MPIEXEC}" -np 2 --oversubscribe "$<TARGET_FILE:rafMpiTests>")
set_tests_properties(asan.mpi.np2 PROPERTIES TIMEOUT 900 ENVIRONMENT
  "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;ASAN_OPTIONS=detect_leaks=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

add_executable(rafStoreFuzz ${raf_testing}/IO/rafStoreFuzz.cxx)
target_link_libraries(rafStoreFuzz PRIVATE raf_io PNG::PNG)
add_test(NAME asan.hostile_corpus
  COMMAND "${RAF_PYTHON}" "${raf_testing}/data/hostile/make_hostile.py"
          "${CMAKE_BINARY_DIR}/hostile-corpus")
set_tests_properties(asan.hostile_corpus PROPERTIES FIXTURES_SETUP asan_corpus TIMEOUT 120)
add_test(NAME asan.fuzz_store_reader
  COMMAND rafStoreFuzz "${CMAKE_BINARY_DIR}/hostile-corpus" "${CMAKE_BINARY_DIR}/fuzz-scratch"
          --iterations 2000 --seed 20261215 --case-seconds 60)
set_tests_properties(asan.fuzz_store_reader PROPERTIES FIXTURES_REQUIRED asan_corpus
  TIMEOUT 900 ENVIRONMENT "${raf_asan}")
