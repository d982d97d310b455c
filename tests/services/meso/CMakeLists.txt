# Tests of the meso-scope cores and services.
felis_test(topology_matcher_test SOURCES topology_matcher_test.cpp LINK felis_localization)
felis_test(leg_odometry_test SOURCES leg_odometry_test.cpp LINK felis_localization)
felis_test(leg_odometry_plant_test SOURCES leg_odometry_plant_test.cpp
  LINK felis_localization felis_locomotion_episode felis_sim_runner felis_sim_scripted_motion TIMEOUT 300)
