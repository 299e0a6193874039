# The testbed file's parser and validator: its own library, below roomba/,
# tracker/ and planning/, so that a daemon reading the file (mint-camera-
# server, mint-calibrate) links only this, common/ and yaml-cpp -- not the
# agent, the planner or the noded. No ZeroMQ either (mint_curve_keys reads
# the key files the testbed names).
add_library(mint_testbed_config STATIC testbed_config.cc robot_model.cc)
target_link_libraries(mint_testbed_config PUBLIC mint_common mint_curve_keys yaml-cpp)

mint_add_cppunit_test(test_testbed_config SOURCES tests/test_testbed_config.cc LIBS mint_testbed_config)
target_compile_definitions(test_testbed_config PRIVATE MINT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
