add_library(mint_common INTERFACE)
target_include_directories(mint_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
