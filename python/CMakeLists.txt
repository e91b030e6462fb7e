# python/vtpipe: the pure-Python reader of .vtlog recordings (docs/python.md). Nothing
# is built; `make install` copies the package, ctest runs its pytest suite.

# Where `cmake --install` puts the package, under the prefix. Debian's python3 searches
# /usr/lib/python3/dist-packages (PREFIX=/usr) and /usr/local/lib/python3.X/dist-packages;
# for PREFIX=/usr/local set this to lib/python3.11/dist-packages or use PYTHONPATH.
set(VTP_PYTHON_INSTALL_DIR "lib/python3/dist-packages"
    CACHE STRING "install directory of the vtpipe Python package, relative to the prefix")
install(DIRECTORY vtpipe DESTINATION ${VTP_PYTHON_INSTALL_DIR}
        PATTERN __pycache__ EXCLUDE)

# Debian's interpreter (the one python3-protobuf, -numpy, -pandas... are installed for),
# ahead of whatever python3 comes first on PATH (pyenv, a venv).
find_program(VTP_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT VTP_PYTHON3)
  find_program(VTP_PYTHON3 NAMES python3 REQUIRED)
endif()

# The suite tests Python code; the C++ reader it compares with runs under ASan in the C++
# tests, so it is left out of sanitizer builds.
if(VTP_BUILD_TESTS AND NOT VTP_SANITIZE)
  # Without the Debian packages (scripts/setup installs them) the test fails on its import.
  add_test(NAME python_tests
           COMMAND ${VTP_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR};VTPIPE_BINARY=$<TARGET_FILE:vtpipe>;MPLBACKEND=Agg")
endif()
