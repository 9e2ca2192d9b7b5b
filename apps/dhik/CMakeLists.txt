add_executable(dhik_cli main.cpp common.cpp cmd_robots.cpp cmd_show.cpp cmd_fk.cpp cmd_ik.cpp cmd_paper.cpp
                        cmd_path.cpp
                        cmd_plot.cpp cmd_view.cpp cmd_import_urdf.cpp)
set_target_properties(dhik_cli PROPERTIES OUTPUT_NAME dhik RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(dhik_cli PRIVATE dhik::dhik CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
dhik_set_warnings(dhik_cli)
install(TARGETS dhik_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# dhik view's page: web/src/*.js and three.js bundled by esbuild (from npm ci --prefix web), then
# web/src/page.html and the bundle embedded as strings (cmake/EmbedFile.cmake).
set(DHIK_WEB ${PROJECT_SOURCE_DIR}/web)
find_program(DHIK_NODE node)
set(DHIK_ESBUILD ${DHIK_WEB}/node_modules/.bin/esbuild)
set(viewer_found OFF)
if(DHIK_NODE AND EXISTS ${DHIK_ESBUILD} AND EXISTS ${DHIK_WEB}/node_modules/three/package.json)
  set(viewer_found ON)
endif()
if(DHIK_BUILD_VIEWER STREQUAL "AUTO")
  set(viewer ${viewer_found})
elseif(DHIK_BUILD_VIEWER)
  set(viewer ON)
  if(NOT viewer_found)
    message(FATAL_ERROR "DHIK_BUILD_VIEWER=ON needs node and web/node_modules: run `npm ci --prefix web`")
  endif()
else()
  set(viewer OFF)
endif()
set(DHIK_VIEWER_BUILT ${viewer} CACHE INTERNAL "dhik view's page is built into the CLI")
if(viewer)
  message(STATUS "dhik view: the viewer is built in (${DHIK_ESBUILD})")
  set(bundle ${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle.js)
  file(GLOB web_sources CONFIGURE_DEPENDS ${DHIK_WEB}/src/*.js)
  add_custom_command(
    OUTPUT ${bundle}
    COMMAND ${DHIK_ESBUILD} src/main.js --bundle --minify --format=iife --target=es2020 --log-level=warning
            --outfile=${bundle}
    WORKING_DIRECTORY ${DHIK_WEB}
    DEPENDS ${web_sources} ${DHIK_WEB}/package-lock.json
    COMMENT "Bundling the viewer (web/src and three.js) with esbuild" VERBATIM)
  # The bundle is inlined in a <script> element, so it must not hold "</script" (esbuild escapes it).
  set(embed ${CMAKE_COMMAND} -DNAMESPACE=dhik::cli -DINCLUDE=viewer.hpp)
  set(embedded ${CMAKE_CURRENT_BINARY_DIR}/viewer_page_html.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle_js.cpp)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_page_html.cpp
    COMMAND ${embed} -DIN=${DHIK_WEB}/src/page.html -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_page_html.cpp
            -DFUNCTION=viewer_page_html -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    DEPENDS ${DHIK_WEB}/src/page.html ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    COMMENT "Embedding the viewer's page" VERBATIM)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle_js.cpp
    COMMAND ${embed} -DIN=${bundle} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle_js.cpp
            -DFUNCTION=viewer_bundle_js -DFORBID=</script -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    DEPENDS ${bundle} ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    COMMENT "Embedding the viewer's bundle" VERBATIM)
  target_sources(dhik_cli PRIVATE ${embedded})
  target_include_directories(dhik_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(dhik_cli PRIVATE DHIK_HAVE_VIEWER=1)
else()
  message(STATUS "dhik view: built without the viewer (DHIK_BUILD_VIEWER=${DHIK_BUILD_VIEWER}; node: ${DHIK_NODE}; "
                 "web/node_modules: run npm ci --prefix web)")
endif()
