# felis_locomotion in the simulation stack: no behaviour node yet, so it walks on the default
# walking provision (services/micro/locomotion/README.md) at S_STIM 0.5: the speed schedule's slow
# end, the set that holds on rough ground (the default scenario's 3 cm field; at S_STIM 1 the robot
# falls there, README "Not done yet").
default_walking_provision:
  enabled: true
  speed_stimulus: 0.5
  turning_rate: 0.0
