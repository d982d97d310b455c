# Th. 3.2.3.1, Fig. 3.15: one speed stimulus swept upward on flat ground; the gait tool labels the
# strides (walk, amble, pace, symmetrical walk, trot in the thesis). As the thesis: S_STIM =
# time step / 1200 from 0 over 6000 steps of 5 ms (30 s), i.e. 0 to 5 at 1/6 per second. felis'
# tau_f (6 /s, README reading 18 of services/micro/locomotion) makes S_STIM 2 the 0.5 s stride of
# the tuned walk and S_STIM 5 a 0.2 s stride.
name: gait_sweep
description: S_STIM ramped from 0 to 5 over 30 s (6000 steps, time step / 1200) on flat ground; the gaits appear in order.
seed: 21
duration: 30
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
walking_provision: {speed_stimulus: 0.0, ramp: 0.1666666667, max: 5.0}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 35}
  min_distance: 1.0
