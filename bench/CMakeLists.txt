find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)

# Micro-benchmarks: FK, FK + Jacobian, IK per call, for every built-in robot.
add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE dhik::dhik benchmark::benchmark)
dhik_set_warnings(bench_kinematics)

# The issue-4 protocol for dhik alone: success, median/mean/p99 per solve, batch throughput.
add_executable(bench_ik bench_ik.cpp)
target_link_libraries(bench_ik PRIVATE dhik::dhik fmt::fmt CLI11::CLI11)
dhik_set_warnings(bench_ik)

# The paper's methods: attenuation schedules and Sigma_J compared.
add_executable(bench_paper bench_paper.cpp)
target_link_libraries(bench_paper PRIVATE dhik::dhik fmt::fmt)
dhik_set_warnings(bench_paper)

# Side by side with Orocos KDL (LMA and NR_JL with random restarts) on the same targets.
if(DHIK_BUILD_KDL_COMPARISON)
  find_package(orocos_kdl REQUIRED)
  add_executable(bench_kdl_compare kdl_compare.cpp)
  target_include_directories(bench_kdl_compare SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(bench_kdl_compare PRIVATE dhik::dhik fmt::fmt CLI11::CLI11 ${orocos_kdl_LIBRARIES})
  dhik_set_warnings(bench_kdl_compare)
endif()

# A million solves in one process; exits 1 when the resident memory grows (FUZZING.md, "Soak").
add_executable(bench_soak ${PROJECT_SOURCE_DIR}/fuzz/soak.cpp)
target_link_libraries(bench_soak PRIVATE dhik::dhik)
dhik_set_warnings(bench_soak)

# Random reachable targets as a target CSV, for the batch benchmark (bench/bench_batch.py).
add_executable(make_targets make_targets.cpp)
target_link_libraries(make_targets PRIVATE dhik::dhik fmt::fmt CLI11::CLI11)
dhik_set_warnings(make_targets)

# Path following (issue 12): generated paths and straight lines, against independent solves.
add_executable(bench_path bench_path.cpp)
target_link_libraries(bench_path PRIVATE dhik::dhik fmt::fmt CLI11::CLI11)
dhik_set_warnings(bench_path)

# Every solution (issue 11): solve_all's closed forms beside lm and auto on the same targets.
add_executable(bench_solve_all bench_solve_all.cpp)
target_link_libraries(bench_solve_all PRIVATE dhik::dhik fmt::fmt CLI11::CLI11)
dhik_set_warnings(bench_solve_all)
