# The web viewer (Web/, issue 7). web.build installs its npm packages when they are missing
# (npm ci) and builds it into the build tree; web.viewer drives that build in headless
# Chromium (Debian's /usr/bin/chromium through playwright-core, software WebGL2) and compares
# the canvas with raf.reconstruct; web.encodings does so for every encoding and method (depth
# layers included), web.editor for the opacity-curve editor, the legend and the view angles;
# web.serve tests `python -m raf serve` without a browser; web.spread runs the viewer's port of
# the spread model (Web/src/spread.ts) in node against raf.spread.
# Screenshots and read-back images go to Testing/web/output in the build tree.
find_program(RAF_NODE node)
find_program(RAF_NPM npm)
if (NOT RAF_NODE OR NOT RAF_NPM)
  message(WARNING "node/npm not found: the web viewer tests will fail until Node.js is installed")
  set(RAF_NODE node)
  set(RAF_NPM npm)
endif ()

set(raf_web_dist "${CMAKE_CURRENT_BINARY_DIR}/web-dist")
add_test(NAME web.build
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/setup_web.sh" "${raf_web_dist}")
set_tests_properties(web.build PROPERTIES FIXTURES_SETUP raf_web TIMEOUT 600
  ENVIRONMENT "RAF_NODE=${RAF_NODE};RAF_NPM=${RAF_NPM}")

add_test(NAME web.viewer
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_viewer.py")
add_test(NAME web.encodings
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_encodings.py")
add_test(NAME web.editor
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_editor.py")
add_test(NAME web.serve
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_serve.py")
add_test(NAME web.spread
  COMMAND "${RAF_PYTHON}" -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_spread_port.py")
set_tests_properties(web.viewer web.encodings web.editor web.serve web.spread PROPERTIES
  FIXTURES_REQUIRED raf_web TIMEOUT 900
  ENVIRONMENT "${RAF_TEST_ENV};RAF_NODE=${RAF_NODE};RAF_WEB_ROOT=${raf_web_dist};RAF_WEB_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}/output")
