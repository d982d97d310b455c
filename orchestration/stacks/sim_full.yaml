# The full felis stack against the Simbody plant (the main job, SPEC §10): the simulation stands in
# for the robot's devices on /sim/hw/*, the HAL services run their sim backends, the micro-scope
# services close the loop, meso localization and behaviour place the robot and steer it along the
# macro planner's path, the planner holds the cognitive map, the recorder writes
# everything to ${run_dir}/run.mcap. The simulation runs in lock-step with every commanding source
# (locomotion, attention's neck, the LRF tilt; sim/sim.yaml), the services read their inputs by
# stamp (Node::lockstep()), so a scenario and seed give the same joint commands in every run; the
# simulation ends the stack when its scenario is over.
name: sim_full
search_paths:
  - ${build_dir}/orchestration/cli
  - ${build_dir}/simulation/service
  - ${build_dir}/hal/dynamixel
  - ${build_dir}/hal/imu
  - ${build_dir}/hal/foot
  - ${build_dir}/hal/lrf
  - ${build_dir}/hal/tof
  - ${build_dir}/services/micro/locomotion
  - ${build_dir}/services/micro/attention
  - ${build_dir}/services/meso/localization
  - ${build_dir}/services/meso/behavior
  - ${build_dir}/services/macro/planner
services:
  - name: recorder
    executable: felis
    managed: false
    # The simulated devices (/sim/hw/*) duplicate the /sensors/* topics the HAL makes of them;
    # hal_tof records its own preview of the cloud (/sensors/tof/cloud_preview).
    args: [record, -o, "${run_dir}/run.mcap", --cloud-every, "3", --cloud-stride, "4",
           --exclude, /sim/hw/joint_states, /sim/hw/joint_commands, /sim/hw/imu, /sim/hw/foot_contacts,
           /sim/hw/lrf/left/scan, /sim/hw/lrf/right/scan, /sim/hw/tof/frames, /sensors/tof/cloud]
    restart: {policy: on-failure}
  - name: hal_dynamixel
    executable: felis_hal_dynamixel
    config: sim/dynamixel.yaml
    args: [--use-sim-time]
    depends_on: [recorder]
  - name: hal_imu
    executable: felis_hal_imu
    config: sim/imu.yaml
    args: [--use-sim-time]
    depends_on: [recorder]
  - name: hal_foot
    executable: felis_hal_foot
    config: sim/foot.yaml
    args: [--use-sim-time]
    depends_on: [recorder]
  - name: hal_lrf
    executable: felis_hal_lrf
    config: sim/lrf.yaml
    args: [--use-sim-time]
    depends_on: [hal_dynamixel]
  - name: hal_tof
    executable: felis_hal_tof
    config: sim/tof.yaml
    args: [--use-sim-time]
    depends_on: [recorder]
  - name: locomotion
    executable: felis_locomotion
    config: sim/locomotion.yaml
    args: [--use-sim-time]
    depends_on: [hal_dynamixel, hal_imu, hal_foot]
  - name: attention
    executable: felis_attention
    config: sim/attention.yaml
    args: [--use-sim-time]
    depends_on: [hal_tof]
  # Meso localization: odometry from the HAL's joint states, IMU and feet, corrected by the topology.
  - name: localization
    executable: felis_localization
    config: sim/localization.yaml
    args: [--use-sim-time]
    depends_on: [hal_dynamixel, hal_imu, hal_foot, attention]
  # The macro planner on the default scenario's terrain (sim/planner.yaml, sim/default_map.txt),
  # placed by /meso/localization/pose; the goal comes from the simulation (the scenario's).
  - name: planner
    executable: felis_planner
    config: sim/planner.yaml
    args: [--use-sim-time]
    depends_on: [recorder]
  # Meso behaviour: the planner's path on the localization's pose -> the walking provision.
  - name: behavior
    executable: felis_behavior
    config: sim/behavior.yaml
    args: [--use-sim-time]
    depends_on: [localization, planner]
  - name: sim
    executable: felis_sim
    config: sim/sim.yaml
    args: [--param, "scenario=${stack_dir}/../../simulation/scenarios/default.yaml",
           --param, "result_file=${run_dir}/result.json", --param, "start_delay=1.0"]
    depends_on: [locomotion, hal_lrf, attention, localization, behavior]
    ends_stack: true
    restart: {policy: never}
    heartbeat_timeout_s: 10
