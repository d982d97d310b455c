# Example nodes: the README's node example (a talker) and a listener; together the minimal stack.
felis_executable(felis_example_talker SOURCES minimal_node.cpp LINK felis_node)
felis_executable(felis_example_listener SOURCES listener.cpp LINK felis_node)
