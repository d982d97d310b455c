# felis_locomotion walking without a behaviour node (e.g. the simulation stack): the default
# walking provision applies while no /meso/behavior/walking_provision is in effect. Every other
# key keeps its default (README); any key of config/locomotion.yaml may be added here.
default_walking_provision:
  enabled: true
  speed_stimulus: 2.0
  turning_rate: 0.0
