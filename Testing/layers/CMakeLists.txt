# Depth layers from the renderer end to end (issue 14): raf_generate.py --depth-layers under
# mpiexec with 1, 2, 3, 4, 5, 6 and 8 processes against the serial unlayered store, in every
# encoding (each held to its documented bound, layer_bounds.py), and 'layered' picked by 'auto'. pytest run by Debian's Python, starting pvbatch and mpiexec.
add_test(NAME layers.generate
  COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_layers_generate.py")
set_tests_properties(layers.generate PROPERTIES
  ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 1200)

# depth_layers in situ: the native path on 1, 2 and 4 ranks and the Catalyst path against the
# offline store (raf_generate.py --depth-layers) of the field the example simulation dumped.
add_test(NAME layers.insitu
  COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_layers_insitu.py")
set_tests_properties(layers.insitu PROPERTIES
  ENVIRONMENT "${RAF_TEST_ENV};RAF_GRAY_SCOTT=$<TARGET_FILE:gray_scott>" TIMEOUT 1200)
