# Benchmark (not a test): the closed loop on the virtual testbed.
add_executable(mint-bench-navigation navigation_bench.cc)
target_link_libraries(mint-bench-navigation PRIVATE mint_agent nlohmann_json::nlohmann_json)
