add_library(mint_baselines STATIC baselines.cc)
target_link_libraries(mint_baselines PUBLIC mint_tracker)

mint_add_cppunit_test(tracker_baselines_test
  SOURCES tests/baselines_test.cc
  LIBS mint_baselines)
