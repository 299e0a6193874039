mint_add_cppunit_test(test_kinematic_agent SOURCES test_kinematic_agent.cc LIBS mint_agent)
mint_add_cppunit_test(test_closed_loop_testbed SOURCES test_closed_loop_testbed.cc LIBS mint_agent opencv_imgcodecs)
mint_add_cppunit_test(test_controller SOURCES test_controller.cc LIBS mint_agent)
mint_add_cppunit_test(test_realtime_agent SOURCES test_realtime_agent.cc LIBS mint_agent_factory)
mint_add_cppunit_test(test_model_testbed SOURCES test_model_testbed.cc LIBS mint_agent_factory)
mint_add_cppunit_test(test_move_outcomes SOURCES test_move_outcomes.cc LIBS mint_agent)
mint_add_cppunit_test(test_blocked_moves SOURCES test_blocked_moves.cc LIBS mint_agent)
mint_add_cppunit_test(test_runaway SOURCES test_runaway.cc LIBS mint_agent)

# The agent's closed-loop testbed with other processes in the loop: robots
# through mint-noded, cameras through mint-camera-server (moved here from
# roomba/ and tracker/ so those modules do not link the agent). Test names
# kept.
mint_add_cppunit_test(roomba_noded_testbed_test SOURCES noded_testbed_test.cc LIBS mint_agent)
target_compile_definitions(roomba_noded_testbed_test PRIVATE MINT_NODED_BIN="$<TARGET_FILE:mint-noded>"
                                                            MINT_ROOMBA_SIM_BIN="$<TARGET_FILE:mint-roomba-sim>")
add_dependencies(roomba_noded_testbed_test mint-noded mint-roomba-sim)
mint_add_cppunit_test(tracker_camera_servers_in_loop_test SOURCES camera_servers_in_loop_test.cc LIBS mint_agent mint_camera_server)
target_compile_definitions(tracker_camera_servers_in_loop_test
  PRIVATE MINT_CAMERA_SERVER_BIN="$<TARGET_FILE:mint-camera-server>")
add_dependencies(tracker_camera_servers_in_loop_test mint-camera-server)
mint_add_cppunit_test(test_camera_faults SOURCES test_camera_faults.cc LIBS mint_agent opencv_imgcodecs)
