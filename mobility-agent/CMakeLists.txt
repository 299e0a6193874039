add_library(mint_agent STATIC
  kinematic_agent.cc
  controller.cc
  controller_cycle.cc
  controller_faults.cc
  controller_runaway.cc
  controller_submit.cc
  closed_loop_testbed.cc closed_loop_markers.cc)
target_link_libraries(mint_agent PUBLIC mint_common mint_reports mint_testbed_config yaml-cpp mint_planning mint_roomba mint_tracker mint_error_model mint_calibrate mint_camera_service)
# Robots with a noded are driven through roomba::NodedClient.
target_link_libraries(mint_agent PUBLIC mint_noded)

foreach(sub planning daemon bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt AND NOT sub IN_LIST MINT_SKIP_MODULES)
    add_subdirectory(${sub})
  endif()
endforeach()
# The one place that picks an agent for a testbed file: embedded virtual
# testbeds, or a running mint-agent (RemoteAgent, in daemon/).
add_library(mint_agent_factory STATIC agent_factory.cc realtime_agent.cc)
target_link_libraries(mint_agent_factory PUBLIC mint_agent mint_agent_daemon)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
