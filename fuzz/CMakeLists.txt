# libFuzzer targets (clang only). Configure as scripts/fuzz.sh does:
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DDHIK_BUILD_FUZZERS=ON \
#     -DDHIK_SANITIZE=address,undefined -DCMAKE_BUILD_TYPE=RelWithDebInfo ...
# DHIK_SANITIZE puts -fsanitize=address,undefined on everything; here the library also gets the
# coverage instrumentation (-fsanitize=fuzzer-no-link) and each target links libFuzzer's main.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "DHIK_BUILD_FUZZERS needs clang (CXX=clang++-14); the fuzz targets are skipped")
  return()
endif()
if(NOT DHIK_SANITIZE MATCHES "address")
  message(STATUS "dhik fuzzers: DHIK_SANITIZE does not include address; findings will be less precise")
endif()

option(DHIK_FUZZ_MASK_KNOWN_BUGS "Steer the fuzzers around library bugs already reported in FUZZING.md" OFF)

target_compile_options(dhik PRIVATE -fsanitize=fuzzer-no-link)

foreach(name fuzz_robot_file fuzz_kinematics fuzz_ik fuzz_targets_csv fuzz_urdf fuzz_analytic fuzz_path)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dhik::dhik)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # test_support.hpp: the reference FK
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  if(DHIK_FUZZ_MASK_KNOWN_BUGS)
    target_compile_definitions(${name} PRIVATE DHIK_FUZZ_MASK_KNOWN_BUGS)
  endif()
endforeach()
