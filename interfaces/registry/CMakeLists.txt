# Topic registry: the one table of topic names, types, QoS classes, rates and units.
felis_library(felis_registry
  SOURCES src/topic_registry.cpp
  PUBLIC_LINK felis_msgs)
