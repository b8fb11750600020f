# The filter under other people's pipelines and decompositions (issue 12): ParaView's own
# pipelines in pvbatch on 1, 2 and 4 processes (ResampleToImage upstream, unstructured input,
# ghost layers, several image blocks per process).
add_test(NAME catalyst.decompositions
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_decompositions.py")
set_tests_properties(catalyst.decompositions PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 1200)

# Legacy Catalyst adaptors in the style of ParaView's examples (the v1, v2 and version-detecting
# script loaders), each passing a different decomposition: image slabs overlapping by one to
# three cells, unstructured grids, several image blocks (multiblock, partitioned), bad inputs.
add_executable(raf_legacy_adaptor legacy_adaptor.cxx)
target_link_libraries(raf_legacy_adaptor PRIVATE
  ParaView::Catalyst ParaView::PythonCatalyst VTK::CommonCore VTK::CommonDataModel MPI::MPI_CXX)
add_test(NAME catalyst.legacy_adaptors
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_legacy_adaptors.py")
set_tests_properties(catalyst.legacy_adaptors PROPERTIES
  ENVIRONMENT "${RAF_TEST_ENV};RAF_LEGACY_ADAPTOR=$<TARGET_FILE:raf_legacy_adaptor>;RAF_SOURCE=${PROJECT_SOURCE_DIR}"
  TIMEOUT 1800)
