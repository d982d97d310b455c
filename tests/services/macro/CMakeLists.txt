# Tests of the macro-scope cores (cognitive map, planners) and the planner service.
felis_test(cognitive_map_test SOURCES cognitive_map_test.cpp LINK felis_cognitive_map)
felis_test(planner_test SOURCES planner_test.cpp LINK felis_planner)
