# Installation paths a user takes: `pip install ./Python` into a fresh venv.
add_test(NAME install.pip
  COMMAND "${RAF_PYTHON}" -m pytest -q -rs -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_pip_install.py")
set_tests_properties(install.pip PROPERTIES ENVIRONMENT "RAF_PYTHON=${RAF_PYTHON}" TIMEOUT 600)
