find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(dhik_tests test_pose.cpp test_fk.cpp test_geometry.cpp test_jacobian.cpp test_robot_file.cpp test_ik_lm.cpp
                          test_paper_solvers.cpp test_targets.cpp test_hostile.cpp test_math.cpp
                          test_analytic.cpp)
target_link_libraries(dhik_tests PRIVATE dhik::dhik GTest::gtest_main)
target_include_directories(dhik_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)  # test_math.cpp tests an internal header
target_compile_definitions(dhik_tests PRIVATE DHIK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
dhik_set_warnings(dhik_tests)
gtest_discover_tests(dhik_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Replaces operator new, so it is a binary of its own; sanitizers bring their own allocator.
if(NOT DHIK_SANITIZE)
  add_executable(dhik_no_alloc_tests test_no_alloc.cpp)
  target_link_libraries(dhik_no_alloc_tests PRIVATE dhik::dhik GTest::gtest_main)
  dhik_set_warnings(dhik_no_alloc_tests)
  gtest_discover_tests(dhik_no_alloc_tests)
endif()

# The examples are run as tests.
if(DHIK_BUILD_EXAMPLES)
  foreach(example 01_fk 02_ik 03_batch 04_paper_methods)
    add_test(NAME example.${example} COMMAND example_${example})
  endforeach()
endif()

# The command line, end to end.
if(DHIK_BUILD_CLI)
  set(DHIK $<TARGET_FILE:dhik_cli>)
  macro(cli_test name regex)
    add_test(NAME cli.${name} COMMAND ${DHIK} ${ARGN})
    set_tests_properties(cli.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}")
  endmacro()
  cli_test(robots "puma560 +6 DoF" robots)
  cli_test(robots_json "\"name\": \"iiwa7\"" robots --json)
  cli_test(show "prismatic.*.0, 300." show scara)
  cli_test(show_json "\"convention\": \"modified\"" show panda --json)
  cli_test(fk_ur5 "position:   -817.250000 -191.450000 -5.491000" fk ur5 0 0 0 0 0 0)
  cli_test(fk_json "\"position\": .\n +88.0,\n +[-0-9.e]+,\n +92[56]" fk panda 0 0 0 0 0 0 0 --json)
  cli_test(ik "status: +converged" ik puma560 --pose 450 200 200 0 60 -30 --budget-ms 0)
  cli_test(ik_json "\"status\": \"converged\"" ik iiwa7 --pose 400 200 600 0 90 0 --json --seed 3 --budget-ms 0)
  cli_test(ik_parallel "status: +converged" ik puma560 --pose 450 200 200 0 60 -30 --solver parallel --paper-tol 1 --threads 2)
  cli_test(ik_jacobian "status: +converged" ik puma560 --pose 450 200 200 0 60 -30 --solver jacobian --paper-tol 1)
  cli_test(ik_scara_unreachable "status: +unreachable" ik scara --pose 500 300 -150 -85 0 0 --solver jacobian --paper-tol 1)
  add_test(NAME cli.ik_unreachable_exit COMMAND ${DHIK} ik scara --pose 500 300 -150 -85 0 0)
  set_tests_properties(cli.ik_unreachable_exit PROPERTIES WILL_FAIL TRUE)
  cli_test(ik_wrong_start "--start needs exactly 6 joint values" ik puma560 --pose 1 2 3 4 5 6 --start 1 2)
  cli_test(fk_wrong_count "q needs exactly 6 joint values" fk puma560 1 2 3)
  cli_test(unknown_robot "neither a built-in robot" fk nosuchrobot 1 2)
  cli_test(bad_file "bad_missing_field.yaml:6: joint 2: field 'd': missing field" show ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_missing_field.yaml)
  cli_test(batch "line,status.*\n2,converged.*\n3,converged.*\n4,converged" ik puma560 --targets ${CMAKE_CURRENT_SOURCE_DIR}/data/targets_puma560.csv --budget-ms 0)
  cli_test(batch_threads "3 targets, 3 converged, 0 not converged, 0 unreadable .2 threads." ik puma560 --targets ${CMAKE_CURRENT_SOURCE_DIR}/data/targets_puma560.csv --budget-ms 0 --threads 2)
  cli_test(batch_bad_row "targets_bad.csv:3: field 'z': not a number .value: abc." ik puma560 --targets ${CMAKE_CURRENT_SOURCE_DIR}/data/targets_bad.csv)
  cli_test(batch_keep_going "3,invalid_input" ik puma560 --targets ${CMAKE_CURRENT_SOURCE_DIR}/data/targets_bad.csv --keep-going --budget-ms 0)
  cli_test(paper "Table II-a.*Table IV.*Averages over random reachable targets.*iiwa7" paper --threads 2)
  set_tests_properties(cli.paper PROPERTIES TIMEOUT 900)
endif()

# find_package(dhik) from an installed tree, proved by building and running a consumer.
add_test(NAME consumer.install COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${PROJECT_BINARY_DIR}/consumer-prefix)
add_test(NAME consumer.configure COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer -B ${PROJECT_BINARY_DIR}/consumer-build
                                         -DCMAKE_PREFIX_PATH=${PROJECT_BINARY_DIR}/consumer-prefix -DCMAKE_BUILD_TYPE=Release)
add_test(NAME consumer.build COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR}/consumer-build)
add_test(NAME consumer.run COMMAND ${PROJECT_BINARY_DIR}/consumer-build/consumer)
set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP installed)
set_tests_properties(consumer.configure PROPERTIES FIXTURES_REQUIRED installed FIXTURES_SETUP configured)
set_tests_properties(consumer.build PROPERTIES FIXTURES_REQUIRED configured FIXTURES_SETUP built TIMEOUT 300)
set_tests_properties(consumer.run PROPERTIES FIXTURES_REQUIRED built)
