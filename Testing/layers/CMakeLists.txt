# Depth layers from the renderer end to end (issue 14): raf_generate.py --depth-layers under
# mpiexec with 1, 2, 3, 4 and 8 processes against the serial unlayered store, in every encoding,
# and the 'layered' method picked by 'auto'. pytest run by Debian's Python, starting pvbatch.
add_test(NAME layers.generate
  COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_layers_generate.py")
set_tests_properties(layers.generate PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 1200)
