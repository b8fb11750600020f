# Depth layers from the renderer end to end (issue 14): raf_generate.py --depth-layers under
# mpiexec with 1, 2, 3, 4 and 8 processes against the serial unlayered store, in every encoding,
# depth_layers refused in situ (not delivered yet), and 'layered' picked by 'auto'. pytest
# run by Debian's Python, starting pvbatch, mpiexec and the example simulation.
add_test(NAME layers.generate
  COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_layers_generate.py")
set_tests_properties(layers.generate PROPERTIES
  ENVIRONMENT "${RAF_TEST_ENV};RAF_GRAY_SCOTT=$<TARGET_FILE:gray_scott>" TIMEOUT 1200)
