# Benchmark (not a test): the closed loop on the virtual testbed.
add_executable(mint-bench-navigation navigation_bench.cc)
target_link_libraries(mint-bench-navigation PRIVATE mint_agent nlohmann_json::nlohmann_json)

# The benchmark's scenario generator and the planner's acceptance of its requests (fast, planner only).
mint_add_cppunit_test(test_nav_scenarios SOURCES test_nav_scenarios.cc LIBS mint_agent)

# Benchmark (not a test): a long closed-loop run with injected faults (issue 11 item 9).
add_executable(mint-bench-soak soak_bench.cc)
target_link_libraries(mint-bench-soak PRIVATE mint_agent nlohmann_json::nlohmann_json)

# The planner's decisions on seeded scenarios against a record (a faster planner must decide the same).
mint_add_cppunit_test(test_plan_decisions SOURCES test_plan_decisions.cc LIBS mint_agent)
target_compile_definitions(test_plan_decisions PRIVATE
  MINT_PLAN_DECISIONS_FILE="${CMAKE_CURRENT_SOURCE_DIR}/testdata/plan_decisions.txt")
