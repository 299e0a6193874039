# The browser view (issue 14): an HTTP server (cpp-httplib) serving the page,
# a run's files as they grow, live updates and the operator's controls.
# mint_view is linked into ns for `./mint run SCRIPT --view`; mint-view
# serves a finished run (`./mint view out/NAME`).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

set(view_assets ${CMAKE_CURRENT_SOURCE_DIR}/assets/index.html ${CMAKE_CURRENT_SOURCE_DIR}/assets/view.css
                ${CMAKE_CURRENT_SOURCE_DIR}/assets/view.js)
list(JOIN view_assets "|" view_assets_arg)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/assets.cc -DFILES=${view_assets_arg} -P
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${view_assets} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the view's page"
  VERBATIM)

add_library(mint_view STATIC server.cc run_files.cc live_link.cc live_view.cc stop_nodeds.cc camera_image.cc
                             ${CMAKE_CURRENT_BINARY_DIR}/assets.cc)
target_link_libraries(mint_view PUBLIC mint_common nlohmann_json::nlohmann_json
                      PRIVATE PkgConfig::HTTPLIB Threads::Threads mint_tracker opencv_core opencv_imgproc)
target_include_directories(mint_view PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(mint-view mint_view_main.cc)
target_link_libraries(mint-view PRIVATE mint_view)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
