# Locomotion steered by a path follower (felis_behavior, `felis sim run --motion navigate`):
# the differential stride turns the robot (README, "Turning") instead of the hip_z turn, which
# tips the slow walk over at the turning rates a path asks for (S_STIM 1, direction 0.6: falls
# within 13 s). Every other key keeps its default.
turn_gain: 0.0
stride_turn_gain: 0.5
