# mint-noded: one robot's driver in its own process (ZeroMQ + protobuf), and
# NodedClient, the agent's RobotPort for it.
add_library(mint_noded STATIC noded_protocol.cc noded_service.cc noded_client.cc noded_flags.cc)
target_link_libraries(mint_noded PUBLIC mint_roomba mint_proto mint_zmq)

add_executable(mint-noded mint_noded_main.cc)
target_link_libraries(mint-noded PRIVATE mint_noded)

mint_add_cppunit_test(roomba_noded_protocol_test SOURCES tests/noded_protocol_test.cc LIBS mint_noded)
mint_add_cppunit_test(roomba_noded_process_test SOURCES tests/noded_process_test.cc LIBS mint_noded)
target_compile_definitions(roomba_noded_process_test PRIVATE MINT_NODED_BIN="$<TARGET_FILE:mint-noded>"
                           MINT_ROOMBA_SIM_BIN="$<TARGET_FILE:mint-roomba-sim>")
add_dependencies(roomba_noded_process_test mint-noded mint-roomba-sim)
