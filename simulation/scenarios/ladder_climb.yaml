# Th. 5.4.5: from the ground, up a vertical ladder without handrail (4 rungs 180 mm apart,
# 455 mm long, top at 710 mm) onto the upper floor, standing there at the end. The body is
# vertical while climbing, so only the base height (not the tilt) counts as a fall.
name: ladder_climb
description: Climb the 4-rung ladder 1 m ahead onto the 0.71 m upper floor and stand there.
seed: 14
duration: 180
world:
  kind: ladder
  distance: 1.0
  rungs: 4
  rung_spacing: 0.18
  rung_length: 0.455
  top_height: 0.71
start: {x: 0, y: 0, yaw_deg: 0}
goal: {x: 1.6, y: 0.0, z: 0.71, tolerance: 0.3}
success:
  reach_goal: true
  no_fall: {min_base_height: 0.05}
