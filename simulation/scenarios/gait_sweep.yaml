# Th. 3.2.3.1, Fig. 3.15: one speed stimulus swept upward on flat ground; the gait tool labels the
# strides (walk, amble, pace, symmetrical walk, trot in the thesis). The thesis sets S_STIM =
# time step / 1200 from 0 over 6000 steps (30 s), i.e. 0 to 5. Here too from 0 over 6000 steps
# of 5 ms, at half that slope (time step / 2400, 0 to 2.5): felis' tau_f makes S_STIM 1 the
# 0.5 s stride of the tuned walk, and the servos cannot follow the 0.1 s stride of S_STIM 5.
name: gait_sweep
description: S_STIM ramped from 0 to 2.5 over 30 s (6000 steps) on flat ground; the gaits appear in order.
seed: 21
duration: 30
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
walking_provision: {speed_stimulus: 0.0, ramp: 0.0833333333, max: 2.5}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 35}
  min_distance: 1.0
