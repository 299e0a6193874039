# tracker/: tags, SIFT features, camera model, frame sources (incl. the
# virtual camera renderer), pose fit and the predictive multi-camera tracker.
add_library(mint_tracker STATIC
  tags.cc
  sift_features.cc
  camera_model.cc
  robot_top.cc
  scene.cc
  frame_source.cc
  virtual_camera.cc
  pose_fit.cc
  tracker.cc
)
target_link_libraries(mint_tracker PUBLIC mint_common ${OpenCV_LIBS} Eigen3::Eigen Threads::Threads)
target_include_directories(mint_tracker PUBLIC ${OpenCV_INCLUDE_DIRS})

# Timing executable (a benchmark, never a test).
add_executable(mint-tracker-timing tools/tracker_timing.cc)
target_link_libraries(mint-tracker-timing PRIVATE mint_tracker)

# One CppUnit executable per unit.
foreach(unit tags camera_model virtual_camera pose_fit tracker frame_source)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${unit}.cc)
    mint_add_cppunit_test(test_tracker_${unit} SOURCES tests/test_${unit}.cc LIBS mint_tracker)
  endif()
endforeach()

# Owned by the second tracker engineer; plugged in when present.
foreach(sub baselines server calibrate bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
