# Message schemas: every .proto under proto/ compiles into felis_msgs.
file(GLOB_RECURSE FELIS_PROTOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/proto/*.proto)
add_library(felis_msgs ${FELIS_PROTOS})
set(FELIS_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/proto_gen)
file(MAKE_DIRECTORY ${FELIS_PROTO_OUT})
protobuf_generate(TARGET felis_msgs LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/proto
  PROTOC_OUT_DIR ${FELIS_PROTO_OUT})
target_include_directories(felis_msgs PUBLIC ${FELIS_PROTO_OUT})
target_link_libraries(felis_msgs PUBLIC protobuf::libprotobuf)
set_target_properties(felis_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(registry)
add_subdirectory(ipc)
add_subdirectory(node)
