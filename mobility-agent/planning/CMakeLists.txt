# mint_planning: path planning (visibility graph over inflated obstacles),
# time parameterization, multi-robot conflict resolution, safety filter.
add_library(mint_planning STATIC
  convex_geometry.cc
  path_planner.cc
  trajectory.cc
  multi_robot.cc
  parked_robots.cc
  order_search.cc
  prioritised_pass.cc
  conflict_resolution.cc
  safety_filter.cc)
target_link_libraries(mint_planning PUBLIC mint_common mint_reports mint_testbed_config Eigen3::Eigen)  # testbed: the robot model (wheelbase)

mint_add_cppunit_test(test_planning_convex_geometry SOURCES tests/test_convex_geometry.cc LIBS mint_planning)
mint_add_cppunit_test(test_planning_path_planner SOURCES tests/test_path_planner.cc LIBS mint_planning)
mint_add_cppunit_test(test_planning_trajectory SOURCES tests/test_trajectory.cc LIBS mint_planning)
mint_add_cppunit_test(test_planning_multi_robot SOURCES tests/test_multi_robot.cc LIBS mint_planning)
mint_add_cppunit_test(test_planning_conflict_checks SOURCES tests/test_conflict_checks.cc LIBS mint_planning)
mint_add_cppunit_test(test_planning_safety_filter SOURCES tests/test_safety_filter.cc LIBS mint_planning)

# Benchmark (not a test): path excess and runtime per plan.
add_executable(mint_planning_bench bench/planning_bench.cc)
target_link_libraries(mint_planning_bench PRIVATE mint_planning)
