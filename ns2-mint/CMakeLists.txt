# ns2-mint: the pure logic (argument checking, coordinates, session) is a
# normal library with unit tests; the ns-facing layer (ns/*.cc) is compiled
# by ns-2's own Makefile through ns2-mint.mk and linked into ns together
# with our static libraries.
add_library(mint_ns2core STATIC move_arguments.cc mint_log.cc session.cc lag_meter.cc fit.cc fidelity.cc twin.cc run_guard.cc
  replay_parse.cc)
target_link_libraries(mint_ns2core PUBLIC mint_agent mint_radio_link nlohmann_json::nlohmann_json)

set(MINT_NS_DIR "${CMAKE_BINARY_DIR}/ns-2.35" CACHE PATH "ns-2.35 source tree prepared by scripts/prepare-ns2.sh")

# Every static library of ours that ns needs: what mint_ns2core and
# mint_agent_factory link, transitively (grouped at link time, so order does
# not matter). System libraries come from pkg-config in ns2-mint.mk.
function(mint_collect_static_libs target out_var)
  set(seen ${${out_var}})
  if(NOT TARGET ${target} OR target IN_LIST seen)
    return()
  endif()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    list(APPEND seen ${target})
  elseif(NOT type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  set(deps "")
  foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(more ${target} ${property})
    if(more)
      list(APPEND deps ${more})
    endif()
  endforeach()
  foreach(dep ${deps})
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${dep}")
    if(dep MATCHES "^mint_" AND NOT dep IN_LIST seen)
      set(${out_var} ${seen})
      mint_collect_static_libs(${dep} ${out_var})
      set(seen ${${out_var}})
    endif()
  endforeach()
  set(${out_var} ${seen} PARENT_SCOPE)
endfunction()
set(mint_ns_libs "")
mint_collect_static_libs(mint_ns2core mint_ns_libs)
mint_collect_static_libs(mint_agent_factory mint_ns_libs)
mint_collect_static_libs(mint_view mint_ns_libs)
set(mint_ns_lib_files "")
foreach(lib ${mint_ns_libs})
  list(APPEND mint_ns_lib_files "$<TARGET_FILE:${lib}>")
endforeach()

if(EXISTS "${MINT_NS_DIR}/Makefile")
  list(JOIN mint_ns_libs " " mint_ns_libs_text)
  message(STATUS "ns links: ${mint_ns_libs_text}")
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
add_executable(mint-render tools/mint_render.cc)
target_link_libraries(mint-render PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_videoio)
target_include_directories(mint-render PRIVATE ${PROJECT_SOURCE_DIR})
