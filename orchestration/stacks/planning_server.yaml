# The planning-server half of the robot PC / planning server split (multi-host): the heavy and
# slow-loop services run here, the HAL and locomotion stay on the robot (robot_pc.yaml). Both
# stacks need FELIS_TRANSPORT_CONFIG pointing at their transport file (transport/*.yaml: the
# wired link's addresses; unicast discovery, no multicast). This half records the whole run and
# runs the macro planner (cognitive map + neural planner) on the topological map of meso
# localization (/meso/localization/map, not published by any service yet).
name: planning_server
search_paths:
  - ${build_dir}/orchestration/cli
  - ${build_dir}/services/macro/planner
services:
  - name: recorder
    executable: felis
    managed: false
    args: [record, -o, "${run_dir}/run.mcap", --split-duration, "600", --cloud-every, "5"]
    env: {FELIS_TRANSPORT_CONFIG: "${stack_dir}/transport/planning_server.yaml"}
    restart: {policy: always}
  - name: planner
    executable: felis_planner
    env: {FELIS_TRANSPORT_CONFIG: "${stack_dir}/transport/planning_server.yaml"}
    depends_on: [recorder]
    restart: {policy: on-failure, max_restarts: 10}
