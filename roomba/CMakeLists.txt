# roomba/: SCI and OI codec, serial transports, the per-robot driver and the
# virtual Roomba (library mint_roomba), the mint-roomba-sim tool, the
# benchmark and the CppUnit tests.
add_library(mint_roomba STATIC
  types.cc
  packets.cc
  sensors.cc
  codec.cc
  fd_transport.cc
  memory_transport.cc
  serial_transport.cc
  virtual_roomba.cc
  sensor_link.cc
  odometry.cc
  step_controller.cc
  driver.cc
  odometry_calibration.cc
  lockstep.cc
  watchdog.cc
)
target_link_libraries(mint_roomba PUBLIC mint_common mint_testbed_config Threads::Threads PRIVATE PkgConfig::SERIALPORT Eigen3::Eigen)

# The virtual Roomba as a tool: a pty on the wall clock.
add_executable(mint-roomba-sim tools/roomba_sim_main.cc)
target_link_libraries(mint-roomba-sim PRIVATE mint_roomba)

# Benchmark (not a test): Table 4 open loop vs the driver's correction.
add_executable(mint-bench-roomba bench/roomba_bench.cc)
target_link_libraries(mint-bench-roomba PRIVATE mint_roomba nlohmann_json::nlohmann_json)

# Tests, one per unit.
mint_add_cppunit_test(roomba_codec_test SOURCES tests/codec_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_sensors_test SOURCES tests/sensors_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_transport_test SOURCES tests/transport_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_virtual_roomba_test SOURCES tests/virtual_roomba_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_odometry_calibration_test SOURCES tests/odometry_calibration_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_step_controller_test SOURCES tests/step_controller_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_driver_test SOURCES tests/driver_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_driver_line_errors_test SOURCES tests/driver_line_errors_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_lockstep_test SOURCES tests/lockstep_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_fuzz_test SOURCES tests/fuzz_test.cc LIBS mint_roomba)
mint_add_cppunit_test(roomba_sim_tool_test SOURCES tests/sim_tool_test.cc LIBS mint_roomba)
target_compile_definitions(roomba_sim_tool_test PRIVATE MINT_ROOMBA_SIM="$<TARGET_FILE:mint-roomba-sim>")
add_dependencies(roomba_sim_tool_test mint-roomba-sim)

# mint-noded (a driver in its own process) and the agent's NodedClient.
if(TARGET mint_proto AND TARGET mint_zmq)
  add_subdirectory(noded)
endif()
