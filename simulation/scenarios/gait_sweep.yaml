# Th. 3.2.3.1, Fig. 3.15: one speed stimulus swept from 0 upward (S_STIM = time step / 1200 at the
# thesis's ~5 ms steps: 1/6 per second, 0 to 5 over 6000 steps) on flat ground; the gait tool labels
# the strides (walk, amble, pace, symmetrical walk, trot in the thesis).
name: gait_sweep
description: S_STIM ramped from 0 to 5 over 30 s on flat ground; the gaits appear in order.
seed: 21
duration: 30
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
walking_provision: {speed_stimulus: 0.0, ramp: 0.16667, max: 5.0}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 35}
  min_distance: 1.0
