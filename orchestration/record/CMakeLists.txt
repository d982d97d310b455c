# MCAP writer/reader (from the public specification) and the topic recorder.
felis_library(felis_mcap SOURCES src/mcap.cpp PUBLIC_LINK protobuf::libprotobuf)
felis_library(felis_recorder SOURCES src/recorder.cpp PUBLIC_LINK felis_mcap felis_ipc felis_registry)
