# The dependency order, the daemons' links and the size limits (issue 10):
# python3 stdlib, reads the source tree and this build's link.txt files.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME structure_check
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_structure.py
          --source ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR}
          --baseline ${CMAKE_CURRENT_SOURCE_DIR}/baseline.txt)
add_test(NAME structure_check_self_test
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_check_structure.py)
