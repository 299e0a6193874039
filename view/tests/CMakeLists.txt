mint_add_cppunit_test(test_view_run_files SOURCES test_run_files.cc LIBS mint_view)
mint_add_cppunit_test(test_view_live_link SOURCES test_live_link.cc LIBS mint_view)
mint_add_cppunit_test(test_view_server SOURCES test_server.cc LIBS mint_view PkgConfig::HTTPLIB)
mint_add_cppunit_test(test_view_camera_image SOURCES test_camera_image.cc LIBS mint_view opencv_imgcodecs)
target_include_directories(test_view_camera_image PRIVATE ${OpenCV_INCLUDE_DIRS})

# The page in a real browser: Debian's chromium headless, driven through the
# DevTools protocol by browser_test.py (Python standard library only), on
# runs of examples/diamond.tcl (live, and against a separate mint-agent) and
# view/tests/shuttle.tcl (replay, the stop latching through later moves)
# by our ns. Screenshots are kept in out/view-test/.
# (view/ is configured before ns2-mint: the prepared ns tree says ns will be built.)
if(EXISTS "${CMAKE_BINARY_DIR}/ns-2.35/Makefile" AND NOT "ns2-mint" IN_LIST MINT_SKIP_MODULES)
  find_program(MINT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  foreach(mode replay live remote latch)
    add_test(NAME view_browser_${mode}
             COMMAND ${MINT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py ${mode} ${CMAKE_BINARY_DIR}/bin
                     ${PROJECT_SOURCE_DIR}/out/view-test)
    set_tests_properties(view_browser_${mode} PROPERTIES TIMEOUT 600)
  endforeach()
endif()
