set(DHIK_EMBEDDED_ROBOTS ${CMAKE_CURRENT_BINARY_DIR}/builtin_robots.cpp)
file(GLOB DHIK_ROBOT_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/robots/*.yaml)
add_custom_command(
  OUTPUT ${DHIK_EMBEDDED_ROBOTS}
  COMMAND ${CMAKE_COMMAND} -DROBOT_DIR=${PROJECT_SOURCE_DIR}/robots -DOUT=${DHIK_EMBEDDED_ROBOTS}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedRobots.cmake
  DEPENDS ${DHIK_ROBOT_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedRobots.cmake
  COMMENT "Embedding built-in robots")

set(DHIK_EMBEDDED_CASES ${CMAKE_CURRENT_BINARY_DIR}/paper_cases_data.cpp)
add_custom_command(
  OUTPUT ${DHIK_EMBEDDED_CASES}
  COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/tests/data/paper_cases.tsv -DOUT=${DHIK_EMBEDDED_CASES}
          -DNAMESPACE=dhik::paper -DFUNCTION=builtin_cases_tsv -DINCLUDE=dhik/paper.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/tests/data/paper_cases.tsv ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
  COMMENT "Embedding the paper's test cases")

add_library(dhik
  error.cpp
  pose.cpp
  robot.cpp
  kinematics.cpp
  geometry.cpp
  ik.cpp
  helper_pool.cpp
  lm_solver.cpp
  analytic_model.cpp
  analytic_solvers.cpp
  arm_angle.cpp
  closed_form.cpp
  solve_all.cpp
  auto_solver.cpp
  paper_solvers.cpp
  batch.cpp
  targets.cpp
  robot_file.cpp
  output_file.cpp
  robot_file_writer.cpp
  io_urdf.cpp
  urdf_to_dh.cpp
  paper_cases.cpp
  paper_experiments.cpp
  path.cpp
  csv.cpp
  text.cpp
  plot.cpp
  view.cpp
  ${DHIK_EMBEDDED_CASES}
  ${DHIK_EMBEDDED_ROBOTS})
add_library(dhik::dhik ALIAS dhik)
target_include_directories(dhik
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(dhik PUBLIC cxx_std_20)
target_link_libraries(dhik PUBLIC Eigen3::Eigen Threads::Threads PRIVATE yaml-cpp fmt::fmt nlohmann_json::nlohmann_json
                           tinyxml2::tinyxml2)
set_target_properties(dhik PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Position-independent code (the Python module links this library) lets GCC assume that any global
# function may be replaced when the program loads, so it neither inlines nor specialises one within
# its own file. Nothing here is meant to be replaced: auto and solve_all run 1 to 4 % fewer
# instructions and 3 % faster without that assumption (BENCHMARKS.md, the seventeenth section).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(dhik PRIVATE -fno-semantic-interposition)
endif()
dhik_set_warnings(dhik)
