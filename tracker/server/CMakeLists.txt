# The camera service, its ZeroMQ transport, the client pool and the tracker's
# remote cameras over it (no testbed-file dependency: the agent links this).
add_library(mint_camera_service STATIC camera_service.cc zmq_transport.cc remote_cameras.cc)
target_link_libraries(mint_camera_service PUBLIC mint_tracker mint_proto mint_zmq)

# The cameras of a testbed file, for the mint-camera-server process.
add_library(mint_camera_server STATIC testbed_cameras.cc)
target_link_libraries(mint_camera_server PUBLIC mint_camera_service mint_calibrate mint_testbed_config)

add_executable(mint-camera-server mint_camera_server_main.cc)
target_link_libraries(mint-camera-server PRIVATE mint_camera_server)

mint_add_cppunit_test(tracker_camera_server_test
  SOURCES tests/camera_server_test.cc
  LIBS mint_camera_server)
