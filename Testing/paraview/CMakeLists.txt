# The plugin in pvpython and in the ParaView GUI (issue 11): transfer functions from ParaView's
# colour maps and presets, progress and abort, the recolour filter, and a GUI workflow test.
foreach (name IN ITEMS transfer_functions progress)
  add_test(NAME paraview.${name}
    COMMAND "${RAF_PVPYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py"
            "${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py")
  set_tests_properties(paraview.${name} PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 600)
endforeach ()
foreach (name IN ITEMS colorspace)
  add_test(NAME paraview.${name}
    COMMAND "${RAF_PVPYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py"
            "${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py")
  set_tests_properties(paraview.${name} PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 600)
endforeach ()
add_test(NAME paraview.generate_presets
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_generate_presets.py")
set_tests_properties(paraview.generate_presets PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 900)
add_test(NAME paraview.colorspace_web
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_colorspace_web.py")
set_tests_properties(paraview.colorspace_web PROPERTIES FIXTURES_REQUIRED raf_web TIMEOUT 300
  ENVIRONMENT "${RAF_TEST_ENV}")
