# `felis bench ipc`: latency versus message size for zero-copy, SHM copy and UDP, with memcpy
# and a bare cross-process wake-up as physical references.
felis_library(felis_bench_ipc SOURCES src/ipc_bench.cpp PUBLIC_LINK felis_ipc PRIVATE_LINK felis_process)
