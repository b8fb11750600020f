# The filter under other people's pipelines and decompositions (issue 12): ParaView's own
# pipelines in pvbatch on 1, 2 and 4 processes (ResampleToImage upstream, unstructured input,
# ghost layers, several image blocks per process).
add_test(NAME catalyst.decompositions
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_decompositions.py")
set_tests_properties(catalyst.decompositions PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 1200)
