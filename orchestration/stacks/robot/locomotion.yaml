# felis_locomotion on the robot: it walks only on a walking provision from the behaviour layer
# (/meso/behavior/walking_provision) or an operator; without one it holds the stand posture.
default_walking_provision:
  enabled: false
# Steered by felis_behavior: the antisymmetric hip_z turn (services/micro/locomotion/config/steering.yaml).
turn_antisymmetric: true
