# tracker/: tags, SIFT features, camera model, frame sources (incl. the
# virtual camera renderer), pose fit and the predictive multi-camera tracker.
add_library(mint_tracker STATIC
  tags.cc
  sift_features.cc
  camera_model.cc
  robot_top.cc
  scene.cc
  frame_source.cc
  opencv_io.cc
  jpeg_codec.cc
  camera_health.cc
  virtual_camera.cc
  pose_fit.cc
  tracker.cc
  tracker_capture.cc
  tracker_rois.cc
)
target_link_libraries(mint_tracker PUBLIC mint_common mint_reports ${MINT_OPENCV_COMPUTE} Eigen3::Eigen Threads::Threads
                      PRIVATE JPEG::JPEG ${CMAKE_DL_LIBS})
target_include_directories(mint_tracker PUBLIC ${OpenCV_INCLUDE_DIRS})

# The OpenCV I/O plug-in (capture devices, video files, image files), loaded
# by opencv_io.cc on first use from where the build puts it.
add_library(mint_opencv_io SHARED capture_sources.cc frame_source.cc)
target_link_libraries(mint_opencv_io PRIVATE mint_common opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_include_directories(mint_opencv_io PRIVATE ${OpenCV_INCLUDE_DIRS})
set_source_files_properties(opencv_io.cc PROPERTIES COMPILE_DEFINITIONS
                            "MINT_OPENCV_IO_PLUGIN=\"$<TARGET_FILE:mint_opencv_io>\"")
add_dependencies(mint_tracker mint_opencv_io)

# pose_source: model: the tracker's measured error model and the tracker it
# stands in for (no rendering, no SIFT). The measured default,
# tracker/error_model.yaml, is built in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/error_model.yaml MINT_ERROR_MODEL_YAML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS error_model.yaml)
configure_file(error_model_builtin.cc.in ${CMAKE_CURRENT_BINARY_DIR}/error_model_builtin.cc @ONLY)
add_library(mint_error_model STATIC error_model.cc model_tracker.cc ${CMAKE_CURRENT_BINARY_DIR}/error_model_builtin.cc)
target_link_libraries(mint_error_model PUBLIC mint_tracker yaml-cpp)

# Timing executable (a benchmark, never a test).
add_executable(mint-tracker-timing tools/tracker_timing.cc)
target_link_libraries(mint-tracker-timing PRIVATE mint_tracker)

# One CppUnit executable per unit.
foreach(unit tags camera_model virtual_camera pose_fit tracker frame_source jpeg_codec camera_health)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${unit}.cc)
    mint_add_cppunit_test(test_tracker_${unit} SOURCES tests/test_${unit}.cc LIBS mint_tracker opencv_imgcodecs)
  endif()
endforeach()

mint_add_cppunit_test(test_tracker_error_model SOURCES tests/test_error_model.cc LIBS mint_error_model)

# Owned by the second tracker engineer; plugged in when present.
foreach(sub baselines server calibrate bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
