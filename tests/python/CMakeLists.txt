# pytest files (test_*.py) and the Python examples (examples/python/*.py), run by CTest with Debian's
# interpreter and the package from the build tree (build/python). No cache or bytecode is written
# into the source tree.
set(DHIK_PYTHON_ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1")
if(DHIK_BUILD_CLI)
  list(APPEND DHIK_PYTHON_ENV "DHIK_CLI=$<TARGET_FILE:dhik_cli>")  # to compare error messages with the CLI's
endif()
file(GLOB DHIK_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(file ${DHIK_PYTHON_TESTS})
  get_filename_component(name ${file} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${name})
  add_test(NAME python.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
  set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${DHIK_PYTHON_ENV}" TIMEOUT 600)
endforeach()

file(GLOB DHIK_PYTHON_EXAMPLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/python/*.py)
foreach(file ${DHIK_PYTHON_EXAMPLES})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME example.python.${name} COMMAND ${Python3_EXECUTABLE} ${file})
  set_tests_properties(example.python.${name} PROPERTIES ENVIRONMENT "${DHIK_PYTHON_ENV}" TIMEOUT 300)
endforeach()

# cmake --install puts an importable package into site-packages (here: the consumer test's prefix).
if(NOT IS_ABSOLUTE "${DHIK_PYTHON_INSTALL_DIR}")
  add_test(NAME python.install COMMAND ${CMAKE_COMMAND} -E env
                                       PYTHONPATH=${PROJECT_BINARY_DIR}/consumer-prefix/${DHIK_PYTHON_INSTALL_DIR}
                                       PYTHONDONTWRITEBYTECODE=1 ${Python3_EXECUTABLE} -c
                                       "import dhik, sys; assert dhik.__file__.startswith(sys.argv[1]), dhik.__file__; print(dhik.Robot.load('ur5'))"
                                       ${PROJECT_BINARY_DIR}/consumer-prefix)
  set_tests_properties(python.install PROPERTIES FIXTURES_REQUIRED installed PASS_REGULAR_EXPRESSION "dhik.Robot\\('ur5'")
endif()
