# Th. 3.2.3.1, Fig. 3.15: one speed stimulus swept upward on flat ground; the gait tool labels the
# strides (walk, amble, pace, symmetrical walk, trot in the thesis). The thesis ramps S_STIM from 0
# to 5 over 6000 steps (time step / 1200); felis' tau_f makes S_STIM 1 the 0.5 s stride and the
# servos cannot follow S_STIM 5, so the sweep spans 0.5..2.5 over 24 s (the range the `sweep`
# problem of tools/optimize is scored on).
name: gait_sweep
description: S_STIM ramped from 0.5 to 2.5 over 24 s on flat ground; the gaits appear in order.
seed: 21
duration: 24
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
walking_provision: {speed_stimulus: 0.5, ramp: 0.083333, max: 2.5}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 35}
  min_distance: 1.0
