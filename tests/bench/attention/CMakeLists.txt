# The attention benchmark's library on a few frames: its JSON lines and the PCL peer's labels.
felis_test(attention_bench_test SOURCES attention_bench_test.cpp LINK felis_bench_attention_core protobuf::libprotobuf
  TIMEOUT 180)

# `felis bench attention` (no DDS participant: no network namespace needed).
felis_test(bench_attention_cli_test SOURCES bench_attention_cli_test.cpp LINK protobuf::libprotobuf TIMEOUT 180)
target_compile_definitions(bench_attention_cli_test PRIVATE FELIS_CLI="$<TARGET_FILE:felis>")
add_dependencies(bench_attention_cli_test felis)
