cmake_minimum_required(VERSION 3.25)
project(dhik VERSION 0.1.0 LANGUAGES CXX DESCRIPTION "Inverse kinematics from a Denavit-Hartenberg table")

set(DHIK_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(DHIK_TOP_LEVEL ON)
endif()

option(DHIK_BUILD_CLI "Build the dhik command-line tool" ON)
option(DHIK_BUILD_TESTS "Build the tests" ${DHIK_TOP_LEVEL})
option(DHIK_BUILD_BENCHMARKS "Build the benchmarks" ${DHIK_TOP_LEVEL})
option(DHIK_BUILD_KDL_COMPARISON "Build the side-by-side benchmark against Orocos KDL" ${DHIK_TOP_LEVEL})
option(DHIK_BUILD_EXAMPLES "Build the examples" ${DHIK_TOP_LEVEL})
option(DHIK_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(DHIK_WARNINGS_AS_ERRORS "Treat warnings as errors" ${DHIK_TOP_LEVEL})
# The 3D view (dhik view) bundles web/src with three.js by esbuild (npm ci --prefix web) at build time.
# AUTO: ON when node and web/node_modules are found at configure time (checked again at every configure).
set(DHIK_BUILD_VIEWER AUTO CACHE STRING "Build dhik view's page into the CLI: ON, OFF or AUTO")
set_property(CACHE DHIK_BUILD_VIEWER PROPERTY STRINGS AUTO ON OFF)
set(DHIK_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")

# Python bindings (python/, tests/python/): ON when Python 3 with its headers, numpy and pybind11 are
# found, and no sanitizer is asked for (a sanitized extension does not load into an unsanitized
# interpreter). Give the interpreter with -DPython3_EXECUTABLE=/usr/bin/python3 (scripts/build.sh
# does): a python3 earlier on PATH may lack numpy.
find_package(Python3 COMPONENTS Interpreter Development NumPy QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(DHIK_PYTHON_FOUND OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(DHIK_PYTHON_FOUND ON)
endif()
if(NOT DHIK_PYTHON_FOUND)
  message(STATUS "dhik: no Python package: Python 3 with numpy and its headers, and pybind11, not found with "
                 "'${Python3_EXECUTABLE}' (give -DPython3_EXECUTABLE=/usr/bin/python3)")
endif()
set(dhik_python_default OFF)
if(DHIK_PYTHON_FOUND AND NOT DHIK_SANITIZE)
  set(dhik_python_default ON)
endif()
option(DHIK_BUILD_PYTHON "Build the Python package (pybind11)" ${dhik_python_default})
if(DHIK_BUILD_PYTHON AND NOT DHIK_PYTHON_FOUND)
  message(FATAL_ERROR "DHIK_BUILD_PYTHON needs Python 3 (Interpreter, Development, NumPy) and pybind11: "
                      "apt-get install python3-dev python3-numpy pybind11-dev (scripts/deps.sh)")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/DhikWarnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tinyxml2 REQUIRED)  # URDF (libtinyxml2-dev; Debian 12 ships its CMake config)

if(DHIK_SANITIZE)
  add_compile_options(-fsanitize=${DHIK_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DHIK_SANITIZE})
endif()

add_subdirectory(src)

if(DHIK_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json REQUIRED)
  add_subdirectory(apps/dhik)
endif()

if(DHIK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(DHIK_BUILD_PYTHON)
  message(STATUS "dhik: Python package with ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
  add_subdirectory(python)
endif()

if(DHIK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(DHIK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(DHIK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Install and export: find_package(dhik) gives dhik::dhik.
include(CMakePackageConfigHelpers)
install(TARGETS dhik EXPORT dhikTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/dhik DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT dhikTargets NAMESPACE dhik:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dhik)
configure_package_config_file(cmake/dhikConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/dhikConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dhik)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dhikConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dhikConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/dhikConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dhik)
