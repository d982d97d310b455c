# Tests of simulation/plant: the servo and contact models (pure), the Simbody plant.
felis_test(sim_servo_model_test SOURCES servo_model_test.cpp LINK felis_sim_plant)
felis_test(sim_contact_model_test SOURCES contact_model_test.cpp LINK felis_sim_plant)
foreach(t model standing gait injury determinism physics allocation)
  felis_test(sim_plant_${t}_test SOURCES plant_${t}_test.cpp
             LINK felis_sim_plant felis_sim_scripted_motion TIMEOUT 300)
endforeach()
