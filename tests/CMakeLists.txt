find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(dhik_tests test_pose.cpp test_random.cpp test_fk.cpp test_geometry.cpp test_jacobian.cpp test_robot_file.cpp test_ik_lm.cpp
                          test_paper_solvers.cpp test_targets.cpp test_hostile.cpp test_math.cpp test_contracts.cpp test_path.cpp
                          test_plot.cpp test_view.cpp test_urdf.cpp
                          test_analytic.cpp)
target_link_libraries(dhik_tests PRIVATE dhik::dhik GTest::gtest_main nlohmann_json::nlohmann_json tinyxml2::tinyxml2 fmt::fmt)  # test_urdf: its own URDF reader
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
  foreach(example 01_fk 02_ik 03_batch 04_paper_methods 05_every_solution)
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
  cli_test(show_class "kinematics: spherical_wrist" show puma560)
  cli_test(show_class_json "\"kinematic_class\": \"three_parallel\"" show ur10 --json)
  cli_test(ik_auto "status: +converged.*iterations: +0" ik ur5 --pose -500 -200 300 90 0 -90 --solver auto)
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
  if(DHIK_BUILD_BENCHMARKS)
    add_test(NAME cli.batch_streaming COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/batch_streaming.sh ${DHIK}
                                              $<TARGET_FILE:make_targets> ${CMAKE_CURRENT_BINARY_DIR}/batch_streaming)
    set_tests_properties(cli.batch_streaming PROPERTIES PASS_REGULAR_EXPRESSION "batch streaming: ok")
  endif()
  add_test(NAME cli.ik_all COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/ik_all.sh ${DHIK} ${CMAKE_CURRENT_BINARY_DIR}/ik_all)
  set_tests_properties(cli.ik_all PROPERTIES PASS_REGULAR_EXPRESSION "ik --all: ok")
  add_test(NAME cli.refusals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/refusals.sh ${DHIK} ${CMAKE_CURRENT_BINARY_DIR}/refusals)
  set_tests_properties(cli.refusals PROPERTIES PASS_REGULAR_EXPRESSION "refusals: ok")
  cli_test(ik_all_table "method: +closed_form .spherical_wrist., complete\nstatus: +converged\nsolutions: +8 " ik puma560 --pose 500 100 300 0 90 0 --all)
  cli_test(ik_default_auto "solver: +auto" ik ur5 --pose -500 -200 300 90 0 -90)
  cli_test(path_json "\"status\": \"complete\",\n +\"waypoints\": 20,\n +\"followed\": 20" path puma560 --start 10 -40 30 0 45 0 --line 500 100 300 0 90 0 --steps 20 --json)
  cli_test(path_labels "max_step_joint,subdivisions,shoulder,elbow,wrist,q1.*\n0,0,1,converged,[^\n]*,right,down,flip," path puma560 --start 10 -40 30 0 45 0 --line 500 100 300 0 90 0 --steps 5)
  # Subdivided steps: the rows step further than the step checked, which the note says; with
  # --keep-subdivisions the subdivisions are rows (waypoint 0's middle pose at fraction 0.5).
  cli_test(path_subdivided_note "steps were subdivided \\(up to 10 poses between two waypoints\\), so rows step up to 15.47 deg \\(joint 3, waypoint 0\\); --keep-subdivisions"
           path puma560 --start 10 -40 30 0 45 0 --line 500 100 300 0 90 0 --steps 5 --max-joint-step 2)
  cli_test(path_keep_subdivisions "\n6,0,0.5,converged,[^\n]*\n.*\n10,0,1,converged,"
           path puma560 --start 10 -40 30 0 45 0 --line 500 100 300 0 90 0 --steps 5 --max-joint-step 2 --keep-subdivisions)
  cli_test(path_refused "path discontinuous at waypoint 0 of 1" path puma560 --start 10 -40 30 0 45 0 --line 500 100 300 0 90 0 --steps 1 --max-depth 0)
  cli_test(path_no_smooth "\"status\": \"complete\",\n +\"waypoints\": 10," path iiwa7 --start 0 30 0 -60 0 45 0 --line 150 0 1100 0 15 0 --steps 10 --no-smooth --json)
  cli_test(path_bad_start "--start needs exactly 6 joint values" path puma560 --start 1 2 --line 1 2 3 4 5 6)
  # The arm angle held: every point in closed form (0 LM iterations), and refused where there is none.
  cli_test(path_arm_angle "\"status\": \"complete\",\n +\"waypoints\": 10,\n +\"followed\": 10,\n +\"iterations\": 0,"
           path iiwa7 --start 20 35 -40 -70 25 60 10 --line 400 -100 700 0 150 0 --steps 10 --secondary arm-angle --json)
  cli_test(ik_hold_value_refused "field '--hold-value'.*: robot 'puma560' holds no joint by default .class spherical_wrist.: give --hold-joint"
           ik puma560 --pose 500 100 300 0 90 0 --hold-value 30)
  cli_test(ik_hold_joint_range "field '--hold-joint': robot 'panda' has 7 joints: --hold-joint is 1 to 7 .value: 9."
           ik panda --pose 400 100 500 0 180 0 --hold-joint 9 --all)
  cli_test(ik_hold_value_needs_auto "field '--hold-value'.*needs --solver auto .the default., --all or --nearest, not --solver lm"
           ik iiwa7 --pose 400 100 600 10 170 20 --hold-value 30 --solver lm)
  cli_test(ik_sigma_needs_parallel "field '--sigma': the parallel solver's option .--solver parallel.; --solver lm does not use it .value: 0.5."
           ik puma560 --pose 500 100 300 0 90 0 --solver lm --sigma 0.5)
  cli_test(ik_attenuation_needs_paper "field '--attenuation': an option of the paper's solvers .--solver jacobian or parallel.; --solver auto does not use it .value: constant."
           ik puma560 --pose 500 100 300 0 90 0 --attenuation constant)
  cli_test(ik_paper_options_parallel "status: +converged"
           ik puma560 --pose 450 200 200 0 60 -30 --solver parallel --paper-tol 1 --candidates 8 --sigma 0.02 --attenuation constant --threads 2)
  cli_test(ik_no_copies_needs_all "field '--no-copies': --no-copies chooses among the copies of --all's and --nearest's solutions"
           ik ur5 --pose 400 200 300 0 180 0 --no-copies)
  cli_test(path_arm_angle_refused "field '--secondary': robot 'puma560' has no arm angle"
           path puma560 --start 10 -40 30 0 45 0 --line 500 100 300 0 90 0 --secondary arm-angle)
  cli_test(paper_plots "wrote 30 figures into" paper --threads 2 --plots ${CMAKE_CURRENT_BINARY_DIR}/paper_plots)
  # URDF in: import-urdf, and ROBOT as a .urdf path with --base/--tip/--units.
  set(URDF ${CMAKE_CURRENT_SOURCE_DIR}/data/urdf)
  # The summary and the file's comment in the robot's units (printed "3.27e-07 rad from 0 deg", the
  # residual in m and rad, on a mm-deg robot).
  cli_test(import_urdf "Snapping within 0.000572958 deg and 0.01 mm; FK residual against the URDF chain [0-9.e-]+ mm, [0-9.e-]+ deg.\n.*shoulder_lift_joint., type: revolute, a: -425, alpha: 0, d: 0, theta: 0, limits: .-360, 360..*snapping: +within 0.000572958 deg and 0.01 mm\nresidual: +[0-9.e-]+ mm, [0-9.e-]+ deg .largest[^\n]*\nsnapped:\n +shoulder_pan_joint: theta offset [0-9.e-]+ deg from 0 deg, snapped\n +shoulder_lift_joint: theta offset 1.87e-05 deg from 0 deg"
           import-urdf ${URDF}/ur5.urdf --base base --units mm-deg)
  cli_test(import_urdf_si "snapping: +within 1e-05 rad and 1e-05 m\nresidual: +[0-9.e-]+ m, [0-9.e-]+ rad .largest[^\n]*\nsnapped:\n +shoulder_lift_joint: theta offset 3.27e-07 rad from 0 rad, snapped"
           import-urdf ${URDF}/ur5.urdf)
  cli_test(import_urdf_out "convention: modified\nsnapping: .*residual: .*written: +.*panda_from_urdf.yaml"
           import-urdf ${URDF}/panda.urdf --tip panda_link8 --convention modified -o ${CMAKE_CURRENT_BINARY_DIR}/panda_from_urdf.yaml)
  cli_test(import_urdf_reads_back "panda_joint4 +revolute +q4.0 +0 +0.0825 +1.5708" show ${CMAKE_CURRENT_BINARY_DIR}/panda_from_urdf.yaml)
  set_tests_properties(cli.import_urdf_out PROPERTIES FIXTURES_SETUP panda_yaml)
  set_tests_properties(cli.import_urdf_reads_back PROPERTIES FIXTURES_REQUIRED panda_yaml)
  cli_test(import_urdf_exact "snapping: +off .exact to 1e-12.\nresidual: +[0-9.]+e-1[3-9] m" import-urdf ${URDF}/ur5.urdf --no-snap -o ${CMAKE_CURRENT_BINARY_DIR}/ur5_exact.yaml)
  cli_test(show_urdf "2-3 +parallel +425 mm apart\n +3-4 +parallel +392.25 mm apart\n +4-5 +intersecting at 90 deg" show ${URDF}/ur5.urdf --base base --units mm-deg)
  cli_test(show_urdf_json ".joints.: .\n +3,\n +4\n +.,\n +.relation.: .coincident." show ${URDF}/stanford.urdf --json)
  cli_test(show_axes_builtin "2-3 +parallel +431.8 mm apart\n +3-4 +skew +20.32 mm apart, at 90 deg" show puma560)
  cli_test(fk_urdf "position:   -817.250000 -191.450000 -5.491000" fk ${URDF}/ur5.urdf --base base --tip tool0 --units mm-deg 0 0 0 0 0 0)
  cli_test(ik_urdf "status: +converged" ik ${URDF}/iiwa7.urdf --tip left_arm/iiwa_link_7 --pose 0.855346 0.340940 1.345108 -2.773552 0.646559 2.406366 --tol 1e-5 --angle-tol 1e-5 --budget-ms 0)
  cli_test(ik_urdf_targets "3 targets, 3 converged" ik ${URDF}/ur5.urdf --base base --units mm-deg --targets ${URDF}/targets_ur5.csv --tol 1e-3 --angle-tol 1e-3 --budget-ms 0 --threads 2)
  cli_test(urdf_bad_file "bad_nan.urdf:9: field '<origin rpy> of joint \"j2\"': must be a finite number .value: 0 NaN 0." show ${URDF}/bad_nan.urdf)
  cli_test(urdf_ambiguous_tip "the tip is ambiguous: 3 leaf links below the base 'panda_link0' .* give the tip link" fk ${URDF}/panda.urdf 0 0 0 0 0 0 0)
  cli_test(urdf_unknown_link "field 'tip': no link of this name .links: panda_link0, panda_link1" ik ${URDF}/panda.urdf --tip nope --pose 0 0 0 0 0 0)
  cli_test(urdf_options_not_urdf "field 'base': the base option is for URDF robots" fk ur5 --base base 0 0 0 0 0 0)
  cli_test(urdf_units_not_urdf "field 'units': the units option is for URDF robots" show puma560 --units mm-deg)
  cli_test(paper "Table II-a.*Table IV.*Averages over random reachable targets.*iiwa7" paper --threads 2)
  set_tests_properties(cli.paper PROPERTIES TIMEOUT 900)
endif()

# Pictures: dhik plot against its golden SVG and with bad traces; dhik view's options.
if(DHIK_BUILD_CLI)
  set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set(traces ${data}/trace_II-a_row3_single.csv ${data}/trace_II-a_row3_parallel.csv)
  add_test(NAME cli.plot_write COMMAND ${DHIK} plot ${traces} --labels "single (Algorithm 1)" "parallel (Algorithm 2)"
                                       --title "puma260, Table II-a, row 3" -o ${CMAKE_CURRENT_BINARY_DIR}/plot.svg)
  add_test(NAME cli.plot_golden COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_CURRENT_BINARY_DIR}/plot.svg
                                        ${data}/plot_golden.svg)
  set_tests_properties(cli.plot_write PROPERTIES FIXTURES_SETUP plot_svg)
  set_tests_properties(cli.plot_golden PROPERTIES FIXTURES_REQUIRED plot_svg)
  cli_test(plot_paper_case "Table II-a, row 3: puma260" plot ${traces} --paper-case II-a 3)
  cli_test(plot_bad_trace "targets_bad.csv:1: field 'header': a trace starts with the header" plot ${data}/targets_bad.csv)
  cli_test(plot_missing_trace "nosuch.csv: cannot open the trace file" plot nosuch.csv)
  cli_test(plot_labels "give one label per trace .2 traces." plot ${traces} --labels one)
  cli_test(plot_paper_case_one_trace "needs two traces" plot ${data}/trace_II-a_row3_single.csv --paper-case II-a 3)
  if(DHIK_VIEWER_BUILT)
    cli_test(view_writes "wrote .*view.html .puma560: 2 configurations, a target, [0-9]+ KB." view puma560 --q 0 0 0 0 0 0
             --pose 450 200 200 0 60 -30 -o ${CMAKE_CURRENT_BINARY_DIR}/view.html)
    cli_test(view_all "wrote .*view_all.html .puma560: 9 configurations" view puma560 --pose 450 200 200 0 60 -30 --all -o
             ${CMAKE_CURRENT_BINARY_DIR}/view_all.html)
    cli_test(view_unreachable "IK did not converge .unreachable.; the view shows the closest configuration found" view
             scara --pose 500 300 -150 -85 0 0 -o ${CMAKE_CURRENT_BINARY_DIR}/view_unreachable.html)
    cli_test(view_bad_configurations "targets_bad.csv:1: field 'header': no column q1" view puma560 --configurations
             ${data}/targets_bad.csv -o ${CMAKE_CURRENT_BINARY_DIR}/view_bad.html)
    cli_test(view_wrong_q "--q needs exactly 6 joint values" view puma560 --q 1 2 -o ${CMAKE_CURRENT_BINARY_DIR}/v.html)
  else()
    cli_test(view_without_viewer "built without the viewer" view puma560 -o ${CMAKE_CURRENT_BINARY_DIR}/view.html)
  endif()
endif()

# The view in a real browser: Debian's Chromium driven by playwright-core from web/node_modules
# (node --test, one browser per file). They need the viewer built in; not run under sanitizers.
if(DHIK_BUILD_CLI AND DHIK_VIEWER_BUILT AND NOT DHIK_SANITIZE)
  find_program(DHIK_CHROMIUM chromium)
  if(DHIK_CHROMIUM AND EXISTS ${PROJECT_SOURCE_DIR}/web/node_modules/playwright-core/package.json)
    foreach(t view view_data)
      add_test(NAME browser.${t} COMMAND ${DHIK_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/browser/${t}.test.mjs)
      set_tests_properties(browser.${t} PROPERTIES TIMEOUT 300 ENVIRONMENT
                           "DHIK=$<TARGET_FILE:dhik_cli>;DHIK_CHROMIUM=${DHIK_CHROMIUM}")
    endforeach()
  else()
    message(STATUS "browser tests: skipped (chromium: ${DHIK_CHROMIUM}; web/node_modules/playwright-core: run npm ci --prefix web)")
  endif()
endif()

# find_package(dhik) from an installed tree, proved by building a consumer in Release and in Debug
# (under the sanitizers too when the tree is built with them) that checks every contract.
add_test(NAME consumer.install COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${PROJECT_BINARY_DIR}/consumer-prefix)
set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP installed)
set(DHIK_CONSUMER_FLAGS "")
if(DHIK_SANITIZE)
  set(DHIK_CONSUMER_FLAGS "-fsanitize=${DHIK_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all")
endif()
foreach(config Release Debug)
  set(dir ${PROJECT_BINARY_DIR}/consumer-${config})
  add_test(NAME consumer.${config}.configure COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer -B ${dir}
                                                    -DCMAKE_PREFIX_PATH=${PROJECT_BINARY_DIR}/consumer-prefix -DCMAKE_BUILD_TYPE=${config}
                                                    "-DCMAKE_CXX_FLAGS=${DHIK_CONSUMER_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${DHIK_CONSUMER_FLAGS}")
  add_test(NAME consumer.${config}.build COMMAND ${CMAKE_COMMAND} --build ${dir})
  add_test(NAME consumer.${config}.run COMMAND ${dir}/consumer)
  set_tests_properties(consumer.${config}.configure PROPERTIES FIXTURES_REQUIRED installed FIXTURES_SETUP configured.${config})
  set_tests_properties(consumer.${config}.build PROPERTIES FIXTURES_REQUIRED configured.${config} FIXTURES_SETUP built.${config} TIMEOUT 300)
  set_tests_properties(consumer.${config}.run PROPERTIES FIXTURES_REQUIRED built.${config} PASS_REGULAR_EXPRESSION "every contract holds")
endforeach()

# The Python package: pytest files and the Python examples (tests/python/CMakeLists.txt).
if(DHIK_BUILD_PYTHON)
  add_subdirectory(python)
endif()
