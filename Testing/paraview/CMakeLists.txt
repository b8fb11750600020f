# The plugin in pvpython and in the ParaView GUI (issue 11): transfer functions from ParaView's
# colour maps and presets, progress and abort, the recolour filter, and a GUI workflow test.
foreach (name IN ITEMS transfer_functions progress presentation)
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
add_test(NAME paraview.recolor
  COMMAND "${RAF_PVPYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py"
          "${CMAKE_CURRENT_SOURCE_DIR}/test_recolor.py" -s)
set_tests_properties(paraview.recolor PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 600)
add_test(NAME paraview.colorspace_web
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_colorspace_web.py")
set_tests_properties(paraview.colorspace_web PROPERTIES FIXTURES_REQUIRED raf_web TIMEOUT 300
  ENVIRONMENT "${RAF_TEST_ENV}")
# The whole loop in the real ParaView application (its own Python shell, session and view).
find_program(RAF_PARAVIEW paraview)
find_program(RAF_XVFB_RUN xvfb-run)
if (RAF_PARAVIEW AND RAF_XVFB_RUN)
  add_test(NAME paraview.gui_workflow
    COMMAND "${RAF_XVFB_RUN}" -a "${RAF_PARAVIEW}"
            "--script=${CMAKE_CURRENT_SOURCE_DIR}/gui_workflow.py" --exit)
  set_tests_properties(paraview.gui_workflow PROPERTIES
    ENVIRONMENT "${RAF_TEST_ENV};RAF_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 300
    PASS_REGULAR_EXPRESSION "RAF_GUI_WORKFLOW ok"
    FAIL_REGULAR_EXPRESSION "RAF_GUI_WORKFLOW FAILED")
endif ()
# The C++ core's colour spaces against vtkColorTransferFunction (VTK linked only here).
add_executable(rafColorSpaceTests rafColorSpaceTests.cxx)
target_link_libraries(rafColorSpaceTests PRIVATE raf_core VTK::RenderingCore VTK::CommonCore
  GTest::gtest_main)
gtest_discover_tests(rafColorSpaceTests TEST_PREFIX "paraview.cxx." DISCOVERY_TIMEOUT 60)
# Every input ParaView can resample (issue 12), straight into the filter on 1, 2 and 4
# processes, against the 1-process result and the offline store of the same resampled field.
add_test(NAME paraview.resample_inputs
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_resample_inputs.py")
set_tests_properties(paraview.resample_inputs PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 1500)
add_test(NAME paraview.abort_mpi
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_abort_mpi.py")
set_tests_properties(paraview.abort_mpi PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 700)
add_test(NAME paraview.generate_inputs
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_generate_inputs.py")
set_tests_properties(paraview.generate_inputs PROPERTIES ENVIRONMENT "${RAF_TEST_ENV}" TIMEOUT 900)
# raf_generate on files that are not image data (issue 12): .vtu, .pvtu, legacy .vtk, Exodus,
# .vtr, .vts, .vtp points, .vtm on 1, 2 and 4 processes against VTK's own resampling of each
# file, and the files it cannot use (one line, exit status 2, no store).
add_test(NAME paraview.generate_resampled
  COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_generate_resampled.py")
set_tests_properties(paraview.generate_resampled PROPERTIES
  ENVIRONMENT "${RAF_TEST_ENV};RAF_PVPYTHON=${RAF_PVPYTHON}" TIMEOUT 1500)

add_executable(rafStoreWriterDefaultTests rafStoreWriterDefaultTests.cxx)
target_link_libraries(rafStoreWriterDefaultTests PRIVATE RAF::Filters raf_core VTK::CommonCore
  GTest::gtest_main)
gtest_discover_tests(rafStoreWriterDefaultTests TEST_PREFIX "paraview.cxx." DISCOVERY_TIMEOUT 60)
