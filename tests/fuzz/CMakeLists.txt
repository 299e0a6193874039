# libFuzzer harnesses of the parsers (README "Fuzzing").
#
# Two halves. In the fuzz build (MINT_FUZZ=ON, clang-14, build/fuzz) this
# builds the harnesses, target mint_fuzz_harnesses. In the normal build it
# registers the tests: fuzz_build (a ctest fixture that configures and
# builds build/fuzz, only the harnesses and the libraries they link) and one
# short seeded run per harness over its checked-in corpus.
set(MINT_FUZZ_HARNESSES
  roomba_codec virtual_roomba noded_service camera_service agent_service radio_request
  testbed_config calibration_file replay_parse cli_flags)

if(MINT_FUZZ)
  add_custom_target(mint_fuzz_harnesses)
  foreach(h ${MINT_FUZZ_HARNESSES})
    add_executable(${h}_fuzz ${h}_fuzz.cc)
    target_link_options(${h}_fuzz PRIVATE -fsanitize=fuzzer)
    target_include_directories(${h}_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    add_dependencies(mint_fuzz_harnesses ${h}_fuzz)
  endforeach()
  target_link_libraries(roomba_codec_fuzz PRIVATE mint_roomba)
  target_link_libraries(virtual_roomba_fuzz PRIVATE mint_roomba)
  target_link_libraries(noded_service_fuzz PRIVATE mint_noded)
  target_link_libraries(camera_service_fuzz PRIVATE mint_camera_service)
  target_link_libraries(agent_service_fuzz PRIVATE mint_agent_factory)
  target_link_libraries(radio_request_fuzz PRIVATE mint_radiod)
  target_link_libraries(testbed_config_fuzz PRIVATE mint_testbed_config)
  target_link_libraries(calibration_file_fuzz PRIVATE mint_calibrate)
  # The fuzz build skips ns2-mint (it needs ns): the parser is one file of it.
  target_sources(replay_parse_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/ns2-mint/replay_parse.cc)
  target_include_directories(replay_parse_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(cli_flags_fuzz PRIVATE mint_noded mint_zmq)
  return()
endif()

set(fuzz_dir ${CMAKE_BINARY_DIR}/fuzz)
add_test(NAME fuzz_build COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build-fuzz.sh ${PROJECT_SOURCE_DIR} ${fuzz_dir})
set_tests_properties(fuzz_build PROPERTIES FIXTURES_SETUP mint_fuzz TIMEOUT 900)

# Runs per harness in the suite: 20 s or less each on a loaded 2-core
# machine (measured: the loaders and the camera server run 10-50 inputs/s
# under ASan, the byte parsers thousands).
set(runs_roomba_codec 15000)
set(runs_virtual_roomba 15000)
set(runs_noded_service 3000)
set(runs_camera_service 150)
set(runs_agent_service 500)
set(runs_radio_request 30000)
set(runs_testbed_config 150)
set(runs_calibration_file 400)
set(runs_replay_parse 40000)
set(runs_cli_flags 10000)
foreach(h ${MINT_FUZZ_HARNESSES})
  add_test(NAME fuzz_${h}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-fuzz.sh ${fuzz_dir}/bin/${h}_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h}
                   -seed=1 -runs=${runs_${h}})
  set_tests_properties(fuzz_${h} PROPERTIES FIXTURES_REQUIRED mint_fuzz TIMEOUT 120)
endforeach()
