# mint-agent: the mobility agent over ZeroMQ + protobuf, and RemoteAgent,
# the MobilityAgent that talks to it (bind rule, CURVE and the REP loop from
# common's mint_zmq).
add_library(mint_agent_daemon STATIC agent_protocol.cc agent_service.cc agent_server.cc remote_agent.cc)
target_link_libraries(mint_agent_daemon PUBLIC mint_agent mint_proto mint_zmq)

add_executable(mint-agent mint_agent_main.cc)
target_link_libraries(mint-agent PRIVATE mint_agent_factory)

mint_add_cppunit_test(test_agent_daemon SOURCES tests/test_agent_daemon.cc LIBS mint_agent_factory)
mint_add_cppunit_test(test_mint_agent_process SOURCES tests/test_mint_agent_process.cc LIBS mint_agent_factory)
target_compile_definitions(test_mint_agent_process PRIVATE MINT_AGENT_BIN="$<TARGET_FILE:mint-agent>")
add_dependencies(test_mint_agent_process mint-agent)

# mint-stop (./mint stop): STOP_NOW straight to every noded of a testbed file.
add_executable(mint-stop mint_stop_main.cc)
target_link_libraries(mint-stop PRIVATE mint_agent mint_noded mint_proto mint_zmq)
