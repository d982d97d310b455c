# The stack of the robot PC (NUC) with the real devices: the HAL services on their serial ports
# (udev symlinks, see each hal/<device>/README.md), locomotion, and the recorder. The quad ToF head
# has no vendor SDK here (hal/tof/README.md), so hal/tof is not part of this stack. Deploy it with
# `felis deploy orchestration/stacks/robot_pc.yaml` (systemd units; orchestration/deploy).
# Single-host: the default loopback transport. For the planning-server split, set
# FELIS_TRANSPORT_CONFIG=orchestration/stacks/transport/robot_pc.yaml for every service.
name: robot_pc
search_paths:
  - ${build_dir}/orchestration/cli
  - ${build_dir}/hal/dynamixel
  - ${build_dir}/hal/imu
  - ${build_dir}/hal/foot
  - ${build_dir}/hal/lrf
  - ${build_dir}/services/micro/locomotion
  - ${build_dir}/services/meso/localization
  - ${build_dir}/services/meso/behavior
services:
  - name: recorder
    executable: felis
    managed: false
    args: [record, -o, "${run_dir}/run.mcap", --split-duration, "600"]
    restart: {policy: always}
  - name: hal_dynamixel
    executable: felis_hal_dynamixel
    config: robot/dynamixel.yaml
    depends_on: [recorder]
    restart: {policy: always, max_restarts: 10, backoff_initial_s: 0.05}
  - name: hal_imu
    executable: felis_hal_imu
    config: robot/imu.yaml
    depends_on: [recorder]
    restart: {policy: always, max_restarts: 10, backoff_initial_s: 0.05}
  - name: hal_foot
    executable: felis_hal_foot
    config: robot/foot.yaml
    depends_on: [recorder]
    restart: {policy: always, max_restarts: 10, backoff_initial_s: 0.05}
  - name: hal_lrf
    executable: felis_hal_lrf
    config: robot/lrf.yaml
    depends_on: [hal_dynamixel]
    restart: {policy: always, max_restarts: 10}
  - name: locomotion
    executable: felis_locomotion
    config: robot/locomotion.yaml
    depends_on: [hal_dynamixel, hal_imu, hal_foot]
    restart: {policy: always, max_restarts: 10, backoff_initial_s: 0.05}
  # Meso localization on its defaults (services/meso/SERVICE.md). Without the ToF head there is no
  # attention service here, hence no topology: it publishes the leg-inertial odometry, and the pose
  # is that odometry (map = odom) until a topology source joins.
  - name: localization
    executable: felis_localization
    depends_on: [hal_dynamixel, hal_imu, hal_foot]
    restart: {policy: always, max_restarts: 10, backoff_initial_s: 0.05}
  # Meso behaviour: follows the planning server's path on the pose, STAND without one.
  - name: behavior
    executable: felis_behavior
    config: robot/behavior.yaml
    depends_on: [localization]
    restart: {policy: always, max_restarts: 10, backoff_initial_s: 0.05}
