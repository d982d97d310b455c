# felis_locomotion in the simulation stack: it walks on the walking provision of felis_behavior
# (/meso/behavior/walking_provision); without one (no path, on arrival, the behaviour node down) it
# holds the stand posture. The steering of services/micro/locomotion/config/steering.yaml (the
# antisymmetric hip_z turn, README "Turning"). The provision's S_STIM is 1 on the default follower: the speed
# schedule's slow knot, the set that holds on rough ground (the default scenario's 3 cm field; at
# S_STIM 2, the tuned walk, the robot falls there, README "Not done yet").
default_walking_provision:
  enabled: false
turn_antisymmetric: true
