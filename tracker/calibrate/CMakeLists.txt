add_library(mint_calibrate STATIC calibration.cc coverage.cc marker_floor.cc calibration_file.cc testbed_writer.cc virtual_markers.cc marker_check.cc piggyback_source.cc)
target_link_libraries(mint_calibrate PUBLIC mint_tracker mint_common ${MINT_OPENCV_COMPUTE} yaml-cpp Eigen3::Eigen)
target_include_directories(mint_calibrate PUBLIC ${OpenCV_INCLUDE_DIRS})

add_executable(mint-calibrate mint_calibrate_main.cc)
target_link_libraries(mint-calibrate PRIVATE mint_calibrate mint_testbed_config opencv_imgcodecs)  # writes PNGs

mint_add_cppunit_test(tracker_calibrate_test
  SOURCES tests/calibration_test.cc tests/coverage_test.cc tests/virtual_calibration_test.cc tests/marker_check_test.cc tests/piggyback_source_test.cc
  LIBS mint_calibrate)
