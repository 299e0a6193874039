add_library(mint_camera_server STATIC camera_service.cc zmq_transport.cc testbed_cameras.cc)
target_link_libraries(mint_camera_server PUBLIC mint_tracker mint_calibrate mint_proto mint_agent mint_zmq)

add_executable(mint-camera-server mint_camera_server_main.cc)
target_link_libraries(mint-camera-server PRIVATE mint_camera_server)

mint_add_cppunit_test(tracker_camera_server_test
  SOURCES tests/camera_server_test.cc
  LIBS mint_camera_server)
