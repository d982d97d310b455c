# Locomotion steered by a path follower (felis_behavior, `felis sim run --motion navigate`): the
# hip_z turn antisymmetric (README, "Turning"), so that a commanded turning rate turns the robot.
# Measured by `felis bench behaviour` (flat ground, seed 201, 30 s): 0.1 and 0.2 rad/s tracked
# within 8 % at S_STIM 1 and 2, both ways, no falls; the mirror-symmetric turn of the defaults
# reaches 0.00-0.03 rad/s or turns the wrong way. Every other key keeps its default.
turn_antisymmetric: true
