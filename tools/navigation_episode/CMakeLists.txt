# The cores that steer the robot in the full stack (planner, path follower, locomotion) joined
# with the plant in-process (and the leg odometry for the pose, or the ground truth): `felis sim
# run --motion navigate`. CGAL stays inside the
# cognitive map's library.
felis_library(felis_navigation_episode
  SOURCES src/navigation_episode.cpp
  PUBLIC_LINK felis_locomotion_episode felis_behavior felis_localization felis_world_map felis_sim_runner
  PRIVATE_LINK felis_planner felis_cognitive_map felis_sim_scripted_motion)
