# Tests for interfaces/registry and the felis.v1 schemas.
set(FELIS_PROTO_ROOT ${PROJECT_SOURCE_DIR}/interfaces/proto)

felis_test(registry_topic_table_test SOURCES topic_registry_test.cpp LINK felis_registry)
target_compile_definitions(registry_topic_table_test PRIVATE
  FELIS_PROTO_DIR="${FELIS_PROTO_ROOT}/felis/v1")

felis_test(registry_schema_roundtrip_test SOURCES schema_roundtrip_test.cpp LINK felis_registry)

# The conventions test reads the schemas with their comments: protoc with source info.
file(GLOB FELIS_REGISTRY_TEST_PROTOS CONFIGURE_DEPENDS ${FELIS_PROTO_ROOT}/felis/v1/*.proto)
set(FELIS_SCHEMA_DESCRIPTOR_SET ${CMAKE_CURRENT_BINARY_DIR}/felis_v1_source_info.binpb)
add_custom_command(OUTPUT ${FELIS_SCHEMA_DESCRIPTOR_SET}
  COMMAND protobuf::protoc --include_source_info --include_imports
          -I ${FELIS_PROTO_ROOT} --descriptor_set_out=${FELIS_SCHEMA_DESCRIPTOR_SET}
          ${FELIS_REGISTRY_TEST_PROTOS}
  DEPENDS ${FELIS_REGISTRY_TEST_PROTOS}
  COMMENT "Descriptor set with source info for registry_schema_conventions_test"
  VERBATIM)
add_custom_target(registry_schema_descriptor_set DEPENDS ${FELIS_SCHEMA_DESCRIPTOR_SET})

felis_test(registry_schema_conventions_test SOURCES schema_conventions_test.cpp LINK felis_registry)
add_dependencies(registry_schema_conventions_test registry_schema_descriptor_set)
target_compile_definitions(registry_schema_conventions_test PRIVATE
  FELIS_SCHEMA_DESCRIPTOR_SET="${FELIS_SCHEMA_DESCRIPTOR_SET}")
