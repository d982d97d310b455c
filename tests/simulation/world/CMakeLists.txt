felis_test(sim_world_test SOURCES world_test.cpp LINK felis_sim_world)
felis_test(sim_worlds_test SOURCES worlds_test.cpp LINK felis_sim_world)
