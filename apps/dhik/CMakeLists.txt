add_executable(dhik_cli main.cpp common.cpp cmd_robots.cpp cmd_show.cpp cmd_fk.cpp cmd_ik.cpp cmd_paper.cpp
               cmd_import_urdf.cpp)
set_target_properties(dhik_cli PROPERTIES OUTPUT_NAME dhik RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(dhik_cli PRIVATE dhik::dhik CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
dhik_set_warnings(dhik_cli)
install(TARGETS dhik_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
