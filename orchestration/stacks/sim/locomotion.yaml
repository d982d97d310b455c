# felis_locomotion in the simulation stack: no behaviour node yet, so it walks on the default
# walking provision (services/micro/locomotion/README.md) at S_STIM 1: the speed schedule's slow
# knot, the set that holds on rough ground (the default scenario's 3 cm field; at S_STIM 2, the
# tuned walk, the robot falls there, README "Not done yet").
default_walking_provision:
  enabled: true
  speed_stimulus: 1.0
  turning_rate: 0.0
