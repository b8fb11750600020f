# The options table (Python/raf/options.json): the C++ in-situ key checks give the same answers
# and messages as Python's raf.options for every key and a spread of good and bad values.
if (TARGET raf_insitu)
  add_executable(raf_options_probe
    options_probe.cxx
    "${PROJECT_SOURCE_DIR}/Adaptor/src/rafInsituKeys.cxx")
  target_include_directories(raf_options_probe PRIVATE
    "${PROJECT_SOURCE_DIR}/Adaptor/src" "${PROJECT_SOURCE_DIR}/Adaptor/include")
  target_link_libraries(raf_options_probe PRIVATE raf_parallel raf_core VTK::nlohmannjson
    MPI::MPI_C)
  add_test(NAME options.cxx_parity
    COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
            "${CMAKE_CURRENT_SOURCE_DIR}/test_keys_cxx.py")
  set_tests_properties(options.cxx_parity PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/Python;RAF_OPTIONS_PROBE=$<TARGET_FILE:raf_options_probe>")
endif ()
