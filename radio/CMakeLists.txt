# radio/: a robot's real wireless interface under its ns-2 node (hybrid
# experiments). The air frame format and clock offset estimate (no
# dependencies), ns's end of the link (linked into ns by ns2-mint), the
# radio daemon and the test rig's channel emulator.
add_library(mint_radio_frame STATIC air_frame.cc clock_sync.cc)
target_link_libraries(mint_radio_frame PUBLIC mint_common)

add_library(mint_radio_link STATIC radio_link.cc)
target_link_libraries(mint_radio_link PUBLIC mint_radio_frame mint_proto mint_zmq Threads::Threads)

add_library(mint_radiod STATIC air_socket.cc radio_service.cc)
target_link_libraries(mint_radiod PUBLIC mint_radio_frame mint_proto mint_zmq)
add_executable(mint-radiod mint_radiod_main.cc)
target_link_libraries(mint-radiod PRIVATE mint_radiod)

add_library(mint_air STATIC channel_emulator.cc)
target_link_libraries(mint_air PUBLIC mint_common nlohmann_json::nlohmann_json)
add_executable(mint-air mint_air_main.cc)
target_link_libraries(mint-air PRIVATE mint_air)

mint_add_cppunit_test(radio_air_frame_test SOURCES tests/air_frame_test.cc LIBS mint_radio_frame)
mint_add_cppunit_test(radio_clock_sync_test SOURCES tests/clock_sync_test.cc LIBS mint_radio_frame)
mint_add_cppunit_test(radio_position_feed_test SOURCES tests/position_feed_test.cc LIBS mint_air)
# The radiod's client allow-list, in a network namespace of the test's own
# (root; skipped otherwise).
add_executable(radio_auth_test tests/radio_auth_test.cc)
target_link_libraries(radio_auth_test PRIVATE mint_radiod mint_radio_link)
add_test(NAME radio_auth_test COMMAND radio_auth_test)
set_tests_properties(radio_auth_test PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)
