# Tcl end-to-end tests: our ns on small scripts, asserting on the trace and
# mint.jsonl. They need the ns target.
if(TARGET ns)
  set(ns_bin ${CMAKE_BINARY_DIR}/bin/ns)
  set(runner ${CMAKE_CURRENT_SOURCE_DIR}/run-ns-test.sh)
  foreach(t move_arrives bad_arguments replay replay_obstacle two_robots_cross realtime)
    add_test(NAME tcl_${t} COMMAND ${runner} ${ns_bin} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.tcl)
  endforeach()
  add_test(NAME tcl_uncaught_error COMMAND ${runner} ${ns_bin} ${CMAKE_CURRENT_SOURCE_DIR}/uncaught_error.tcl
           --fails "mint-move: speed must be a number, not \"fast\"")
  add_test(NAME tcl_example_diamond COMMAND ${runner} ${ns_bin} ${PROJECT_SOURCE_DIR}/examples/diamond.tcl
           --check ${CMAKE_CURRENT_SOURCE_DIR}/check_diamond.tcl)
  add_test(NAME tcl_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep.sh)
  set_tests_properties(tcl_sweep PROPERTIES TIMEOUT 600)
  # ns-2's own setdest, built from the ns-2 source tree ns is built from:
  # the replay tests replay the scenarios it writes.
  set(setdest_src ${MINT_NS_DIR}/indep-utils/cmu-scen-gen/setdest/setdest.cc)
  set(setdest_bin ${CMAKE_BINARY_DIR}/bin/setdest)
  add_custom_command(OUTPUT ${setdest_bin}
    COMMAND ${CMAKE_CXX_COMPILER} -std=gnu++98 -fpermissive -O2 -w -Dstand_alone -DCPP_NAMESPACE=std -I${MINT_NS_DIR}
            ${setdest_src} ${MINT_NS_DIR}/tools/rng.cc -o ${setdest_bin} -lm
    DEPENDS ${setdest_src} COMMENT "Building ns-2's setdest" VERBATIM)
  add_custom_target(setdest ALL DEPENDS ${setdest_bin})
  foreach(size "6 6" "14 12")
    string(REPLACE " " ";" args ${size})
    list(GET args 0 nodes)
    list(GET args 1 robots)
    add_test(NAME tcl_replay_setdest_${nodes}_on_${robots}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay_setdest.sh ${ns_bin} ${setdest_bin} ${nodes} ${robots} 60)
    set_tests_properties(tcl_replay_setdest_${nodes}_on_${robots} PROPERTIES TIMEOUT 600)
  endforeach()
  foreach(file replay-bm.movements replay-bm.ns_movements)
    add_test(NAME tcl_replay_bonnmotion_${file} COMMAND ${runner} ${ns_bin} ${CMAKE_CURRENT_SOURCE_DIR}/replay_bonnmotion.tcl)
    set_tests_properties(tcl_replay_bonnmotion_${file} PROPERTIES TIMEOUT 600 ENVIRONMENT MINT_BM_FILE=${file})
  endforeach()
  # The example suite: each example end to end, its claims checked on its outputs.
  foreach(example replay-setdest crossing obstacle-detour aodv-break four-moving)
    string(REPLACE "-" "_" check ${example})
    add_test(NAME tcl_example_${check} COMMAND ${runner} ${ns_bin} ${PROJECT_SOURCE_DIR}/examples/${example}.tcl
             --check ${CMAKE_CURRENT_SOURCE_DIR}/check_${check}.tcl)
    set_tests_properties(tcl_example_${check} PROPERTIES TIMEOUT 900)
  endforeach()
  add_test(NAME tcl_render COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/render.sh ${ns_bin} ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(tcl_render PROPERTIES TIMEOUT 600)
  # ./mint check and the README's tutorial, through the ./mint script itself.
  add_test(NAME tcl_mint_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mint_check.sh)
  add_test(NAME tcl_tutorial COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tutorial.sh)
  set_tests_properties(tcl_mint_check tcl_tutorial PROPERTIES TIMEOUT 900)
  # Ending a run mid-move stops the robots and flushes the outputs: signals,
  # exit, an uncaught error, and (through mint-agent) the agent dying.
  foreach(case term-rt int-rt twice-rt exit-rt term-virtual error-virtual)
    add_test(NAME tcl_ending_${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ending.sh ${CMAKE_BINARY_DIR}/bin ${case})
    set_tests_properties(tcl_ending_${case} PROPERTIES TIMEOUT 180)
  endforeach()
  # mint-plot on damaged records: skipped by line, or an error, never an abort.
  add_test(NAME tcl_plot_bad_records COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plot_bad_records.sh ${CMAKE_BINARY_DIR}/bin/mint-plot)
  # A full disk (1 MiB tmpfs; skipped without mount) ends the run naming the file.
  foreach(fill jsonl trace removed)
    add_test(NAME tcl_full_disk_${fill} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/full_disk.sh ${ns_bin} ${fill})
    set_tests_properties(tcl_full_disk_${fill} PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77)
  endforeach()
  if(TARGET mint-agent)
    add_test(NAME tcl_ending_agent-dies COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ending.sh ${CMAKE_BINARY_DIR}/bin agent-dies)
    set_tests_properties(tcl_ending_agent-dies PROPERTIES TIMEOUT 180)
    add_test(NAME tcl_remote_agent COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/remote_agent.sh ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(tcl_remote_agent PROPERTIES TIMEOUT 600)
  endif()
  if(TARGET mint-agent AND TARGET mint-camera-server AND TARGET mint-noded)
    add_test(NAME tcl_distributed COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/distributed.sh ${CMAKE_BINARY_DIR}/bin)
    set_tests_properties(tcl_distributed PROPERTIES TIMEOUT 300)
  endif()
  set_tests_properties(tcl_move_arrives tcl_bad_arguments tcl_replay tcl_replay_obstacle tcl_two_robots_cross tcl_realtime tcl_uncaught_error tcl_example_diamond PROPERTIES TIMEOUT 600)
endif()
