# The Python package dhik: the compiled module dhik._dhik (pybind11) beside python/dhik/*.py(i),
# laid out in the build tree as an importable package, build/python/dhik/, and installed into
# site-packages.
pybind11_add_module(dhik_python MODULE src/module.cpp src/robot.cpp src/solve.cpp src/bench_helpers.cpp)
set_target_properties(dhik_python PROPERTIES OUTPUT_NAME _dhik LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/dhik)
target_link_libraries(dhik_python PRIVATE dhik::dhik fmt::fmt)
target_compile_definitions(dhik_python PRIVATE DHIK_VERSION="${PROJECT_VERSION}")
dhik_set_warnings(dhik_python)

set(DHIK_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(file ${DHIK_PYTHON_FILES})
  configure_file(dhik/${file} ${PROJECT_BINARY_DIR}/python/dhik/${file} COPYONLY)
endforeach()

# Where `cmake --install` puts the package, relative to the prefix: the site-packages directory
# that this interpreter searches under CMAKE_INSTALL_PREFIX (Debian: lib/python3/dist-packages for
# /usr, lib/python3.11/dist-packages for /usr/local), else lib/python3.X/site-packages (then add it
# to PYTHONPATH). Set DHIK_PYTHON_INSTALL_DIR to choose; an absolute path ignores the prefix.
if(NOT DEFINED DHIK_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import site,sys; p=sys.argv[1].rstrip('/')+'/'; print(next((d[len(p):] for d in site.getsitepackages() if d.startswith(p)), ''))"
            ${CMAKE_INSTALL_PREFIX}
    OUTPUT_VARIABLE dhik_site OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT dhik_site)
    set(dhik_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
  endif()
  set(DHIK_PYTHON_INSTALL_DIR ${dhik_site} CACHE STRING "Where cmake --install puts the dhik Python package")
endif()
install(TARGETS dhik_python LIBRARY DESTINATION ${DHIK_PYTHON_INSTALL_DIR}/dhik)
foreach(file ${DHIK_PYTHON_FILES})
  install(FILES dhik/${file} DESTINATION ${DHIK_PYTHON_INSTALL_DIR}/dhik)
endforeach()
