# The hybrid experiments on the namespace rig (needs root for network
# namespaces; skipped with a message where they cannot be made).
if(TARGET ns AND TARGET mint-radiod AND TARGET mint-air)
  foreach(case relay static faults)
    add_test(NAME hybrid_${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hybrid_test.sh ${CMAKE_BINARY_DIR}/bin ${case})
    set_tests_properties(hybrid_${case} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  endforeach()
endif()
