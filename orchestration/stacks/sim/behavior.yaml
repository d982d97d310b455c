# felis_behavior in the simulation stack (run with --use-sim-time): follows the planner's path on
# the localization's pose at S_STIM 2 (0.29 m/s, the tuned walk), turning rates up to 0.2 rad/s
# (tracked within 8 % by locomotion's antisymmetric turn at S_STIM 1 and 2, `felis bench
# behaviour`). In-process on the default scenario with the true pose (`felis sim run --motion
# navigate --behavior-params` this file, seeds 301-310) it reaches the goal 10 of 10 in 28-33 s;
# at the defaults' S_STIM 1 (0.115 m/s) it took 95-112 s (seeds 101-110). In the stack on seed 42
# the leg odometry was 0.37 m off at the goal after 50 s at S_STIM 2, and 1.17 m off after 150 s at
# S_STIM 1, still short of it.
cruise_speed: 0.29
max_turning_rate: 0.2
# Arrived when the pose estimate is within 0.15 m of the goal (the core's default is 0.25, the goal's
# tolerance 0.35): stopping at 0.25 left 0.1 m for the localization's error, and seeds 301-303
# stood 0.31-0.48 m from the goal with estimates 0.06-0.24 m off (2026-12-21).
arrival_tolerance: 0.15
