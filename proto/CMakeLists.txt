# C++ for the one wire schema (mint.v1). Consumers link mint_proto and
# include "mint.pb.h"; proto/wire_checks.hpp is what the daemons check a parsed request with.
find_package(Protobuf REQUIRED)

add_library(mint_proto STATIC mint.proto)
protobuf_generate(TARGET mint_proto LANGUAGE cpp
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(mint_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mint_proto PUBLIC protobuf::libprotobuf)
set_target_properties(mint_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated code is not ours to keep warning-clean.
target_compile_options(mint_proto PRIVATE -w)
