add_library(mint_common INTERFACE)
target_include_directories(mint_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})

# The ZeroMQ bind rule, CURVE keys, client allow-lists (ZAP), REP loop and
# daemon skeleton (flags, key generation, stop signals) every daemon shares.
add_library(mint_zmq STATIC src/zmq_link.cc src/daemon.cc)
target_link_libraries(mint_zmq PUBLIC mint_common PkgConfig::ZMQ)
