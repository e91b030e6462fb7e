# python/vtpipe: the pure-Python reader of .vtlog recordings (docs/python.md). Nothing
# is built; `make install` copies the package, ctest runs its pytest suite.

# Debian's interpreter (the one python3-protobuf, -numpy, -pandas... are installed for),
# ahead of whatever python3 comes first on PATH (pyenv, a venv).
find_program(VTP_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT VTP_PYTHON3)
  find_program(VTP_PYTHON3 NAMES python3 REQUIRED)
endif()

# Where `cmake --install` puts the package, under the prefix: lib/python3.X/dist-packages,
# X the interpreter's minor version, which Debian's python3 searches under /usr/local (the
# default prefix) and under /usr alike.
execute_process(COMMAND ${VTP_PYTHON3} -c "import sys; print(sys.version_info[1])"
                OUTPUT_VARIABLE vtp_python_minor OUTPUT_STRIP_TRAILING_WHITESPACE)
set(VTP_PYTHON_INSTALL_DIR "lib/python3.${vtp_python_minor}/dist-packages"
    CACHE STRING "install directory of the vtpipe Python package, relative to the prefix")
install(DIRECTORY vtpipe DESTINATION ${VTP_PYTHON_INSTALL_DIR}
        PATTERN __pycache__ EXCLUDE)

# The suite tests Python code; the C++ reader it compares with runs under ASan in the C++
# tests, so it is left out of sanitizer builds.
if(VTP_BUILD_TESTS AND NOT VTP_SANITIZE)
  # Without the Debian packages (scripts/setup installs them) the test fails on its import.
  add_test(NAME python_tests
           COMMAND ${VTP_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR};VTPIPE_BINARY=$<TARGET_FILE:vtpipe>;MPLBACKEND=Agg")
endif()
