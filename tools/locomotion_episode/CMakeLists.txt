# One closed-loop locomotion episode (controller core + Simbody plant, in-process, lock-step at
# the 5 ms control period): what the optimizers, the benchmark and felis_locomotion_episode run.
felis_library(felis_locomotion_episode
  SOURCES src/locomotion_episode.cpp src/scenario_walk.cpp
  PUBLIC_LINK felis_locomotion felis_gait_analysis felis_sim_plant felis_sim_world felis_sim_runner
    felis_sim_scripted_motion)
