# MCAP writer/reader (from the public specification) and the topic recorder.
felis_library(felis_mcap SOURCES src/mcap.cpp PUBLIC_LINK protobuf::libprotobuf)
