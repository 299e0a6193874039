add_library(mint_common INTERFACE)
target_include_directories(mint_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})

# CURVE key files and the loopback rule, without libzmq (the testbed file's
# loader needs them; it must not link ZeroMQ).
add_library(mint_curve_keys STATIC src/curve_keys.cc)
target_link_libraries(mint_curve_keys PUBLIC mint_common)

# What the agent reports (event kinds, pose origins, move outcome reasons)
# and their mint.jsonl spelling: below planning/, which reports events too.
add_library(mint_reports STATIC src/reports.cc)
target_link_libraries(mint_reports PUBLIC mint_common)

# The ZeroMQ bind rule, CURVE keys, client allow-lists (ZAP), REP loop and
# daemon skeleton (flags, key generation, stop signals) every daemon shares.
add_library(mint_zmq STATIC src/zmq_link.cc src/daemon.cc)
target_link_libraries(mint_zmq PUBLIC mint_common mint_curve_keys PkgConfig::ZMQ)

# The testbed file (common/testbed/): below every module that reads it.
add_subdirectory(testbed)

mint_add_cppunit_test(test_reports SOURCES tests/test_reports.cc LIBS mint_reports)
