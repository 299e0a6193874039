# ns2-mint: the pure logic (argument checking, coordinates, session) is a
# normal library with unit tests; the ns-facing layer (ns/*.cc) is compiled
# by ns-2's own Makefile through ns2-mint.mk and linked into ns together
# with our static libraries.
add_library(mint_ns2core STATIC move_arguments.cc session.cc lag_meter.cc)
target_link_libraries(mint_ns2core PUBLIC mint_agent nlohmann_json::nlohmann_json)

set(MINT_NS_DIR "${CMAKE_BINARY_DIR}/ns-2.35" CACHE PATH "ns-2.35 source tree prepared by scripts/prepare-ns2.sh")

# Every static library that may end up in ns (grouped at link time, so order
# does not matter).
set(mint_ns_libs mint_ns2core mint_agent mint_agent_factory)
foreach(lib mint_planning mint_roomba mint_tracker mint_calibrate mint_proto mint_agent_daemon mint_camera_server mint_camera_service mint_zmq)
  if(TARGET ${lib})
    list(APPEND mint_ns_libs ${lib})
  endif()
endforeach()
set(mint_ns_lib_files "")
foreach(lib ${mint_ns_libs})
  list(APPEND mint_ns_lib_files "$<TARGET_FILE:${lib}>")
endforeach()

if(EXISTS "${MINT_NS_DIR}/Makefile")
  add_custom_target(ns ALL
    COMMAND "${PROJECT_SOURCE_DIR}/scripts/build-ns.sh" "${MINT_NS_DIR}" "${PROJECT_SOURCE_DIR}"
      "${CMAKE_CURRENT_BINARY_DIR}/ns-objs" "${CMAKE_CURRENT_BINARY_DIR}/ns-make.log" "${CMAKE_BINARY_DIR}/bin/ns"
      ${mint_ns_lib_files}
    COMMENT "Building ns-2.35 with ns2-mint (log: ${CMAKE_CURRENT_BINARY_DIR}/ns-make.log)"
    VERBATIM)
  add_dependencies(ns ${mint_ns_libs})
else()
  message(STATUS "ns-2.35 tree not prepared at ${MINT_NS_DIR}: run ./mint to build ns")
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()

add_executable(mint-plot tools/mint_plot.cc)
target_link_libraries(mint-plot PRIVATE mint_ns2core nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
