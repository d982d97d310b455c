# felis_behavior in the simulation stack (run with --use-sim-time): follows the planner's path on
# the localization's pose, on the defaults (services/meso/behavior/README.md): S_STIM 1 (0.115 m/s)
# also while steering, turning rates up to 0.2 rad/s (tracked within 8 % by locomotion's
# antisymmetric turn, `felis bench behaviour`).
cruise_speed: 0.115
max_turning_rate: 0.2
