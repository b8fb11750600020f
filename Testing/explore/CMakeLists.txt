# Exploration from the RAF alone (issue 5): stores rendered by pvbatch with ground truth, and
# the error of every reconstruction against it; raf_recolor.py in pvpython (render view under
# xvfb-run); the cross-check against ParaView's own volume rendering. The tests are pytest
# files run by Debian's Python, which start pvbatch / pvpython as subprocesses.
find_program(RAF_XVFB_RUN xvfb-run REQUIRED)

foreach (name IN ITEMS truth recolor crosscheck prototypes)
  add_test(NAME explore.${name}
    COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
            "${CMAKE_CURRENT_SOURCE_DIR}/test_explore_${name}.py")
  set_tests_properties(explore.${name} PROPERTIES
    ENVIRONMENT "${RAF_TEST_ENV};RAF_PVPYTHON=${RAF_PVPYTHON};RAF_PYTHON=${RAF_PYTHON};RAF_XVFB_RUN=${RAF_XVFB_RUN}"
    TIMEOUT 900)
endforeach ()
