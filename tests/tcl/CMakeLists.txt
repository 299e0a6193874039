# Tcl end-to-end tests: our ns on small scripts, asserting on the trace and
# mint.jsonl. They need the ns target.
if(TARGET ns)
  set(ns_bin ${CMAKE_BINARY_DIR}/bin/ns)
  set(runner ${CMAKE_CURRENT_SOURCE_DIR}/run-ns-test.sh)
  foreach(t move_arrives bad_arguments replay two_robots_cross realtime)
    add_test(NAME tcl_${t} COMMAND ${runner} ${ns_bin} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.tcl)
  endforeach()
  add_test(NAME tcl_uncaught_error COMMAND ${runner} ${ns_bin} ${CMAKE_CURRENT_SOURCE_DIR}/uncaught_error.tcl
           --fails "mint-move: speed must be a number, not \"fast\"")
  add_test(NAME tcl_example_diamond COMMAND ${runner} ${ns_bin} ${PROJECT_SOURCE_DIR}/examples/diamond.tcl
           --check ${CMAKE_CURRENT_SOURCE_DIR}/check_diamond.tcl)
  add_test(NAME tcl_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep.sh)
  set_tests_properties(tcl_sweep PROPERTIES TIMEOUT 600)
  if(TARGET mint-agent)
    add_test(NAME tcl_remote_agent COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/remote_agent.sh ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(tcl_remote_agent PROPERTIES TIMEOUT 600)
  endif()
  if(TARGET mint-agent AND TARGET mint-camera-server AND TARGET mint-noded)
    add_test(NAME tcl_distributed COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/distributed.sh ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(tcl_distributed PROPERTIES TIMEOUT 300)
  endif()
  set_tests_properties(tcl_move_arrives tcl_bad_arguments tcl_replay tcl_two_robots_cross tcl_realtime tcl_uncaught_error tcl_example_diamond PROPERTIES TIMEOUT 600)
endif()
