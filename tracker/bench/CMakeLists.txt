# The tracking benchmark (`./mint bench tracking`): a separate executable,
# never part of ctest.
add_executable(mint-bench-tracking mint_bench_tracking_main.cc bench_world.cc measured_error_model.cc tracking_cases.cc)
target_link_libraries(mint-bench-tracking PRIVATE mint_error_model mint_baselines mint_calibrate mint_tracker nlohmann_json::nlohmann_json)
