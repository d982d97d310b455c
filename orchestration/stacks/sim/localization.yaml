# felis_localization against the simulation (run with --use-sim-time): leg-inertial odometry at the
# control rate (one tick per /sensors/joint_states, 200 Hz), corrected by the topology of
# felis_attention (15 Hz). The attention's region of interest (sim/attention.yaml) keeps its nodes on
# the ground ahead of the legs: on open ground the match constrains z, roll and pitch only, and x, y
# and yaw follow the odometry (health: "constrained [z roll pitch]"); walls and obstacles in view
# constrain the rest. The values are the defaults (services/meso/README.md lists every key) but for
# the matcher's independent_matches and prior_floor_*: the ~1 % leg odometry is trusted over the
# GNG-lagged match frame by frame (bench/localization uses prior_floor_* and independent_matches 0.1).
robot_description: ""     # the default felis_cat.yaml
odometry_rate: 50.0        # Hz, /meso/localization/odometry (the registry's rate)
pose_rate: 10.0            # Hz, poses between topology frames
map_period: 1.0            # s
full_map_every: 10         # every 10th map publication is the full map
max_map_nodes: 100000
odometry_buffer: 2.0       # s of odometry poses for the frames' priors
max_prior_gap: 0.1         # s
imu_timeout: 0.1           # s
feet_timeout: 0.1          # s
use_joint_velocities: true
matcher:
  stable_frames: 3
  stable_angle: 0.1745     # rad (10 deg)
  stable_distance: 0.01    # m along the node's normal over stable_frames (map frame)
  stable_fraction: 0.2     # of the base's motion along that normal
  gng_lag: 9.0             # frames (eta1 0.08, about one sample per node per frame)
  lag_scale: 0.002         # m
  robust_scale: 0.02       # m, Cauchy
  # 0.1 until the odometry learnt its gyro's bias standing still; since, the match made the pose
  # worse than the odometry alone: replayed on the main job's seeds 321-330 (felis_bench_localization_replay),
  # final x-y error mean 0.158 m at 0.1, 0.096 at 0.02, 0.079 at 0.005, odometry alone 0.072 m.
  independent_matches: 0.005
  prior_floor_translation: 0.001  # m per frame
  prior_floor_rotation: 0.001     # rad per frame (yaw)
  prior_floor_tilt: 1.0e-4        # rad per frame (roll, pitch)
  gate_chi2: 22.5
  merge_weight_cap: 50.0
  match_radius: 0.15       # m
  normal_angle: 0.349      # rad (20 deg)
  max_iterations: 20
  converged_translation: 1.0e-5  # m
  converged_rotation: 1.0e-5     # rad
  degenerate_ratio: 1.0e-3
  min_matches: 6
  merge_distance: 0.06     # m
  confidence_observations: 5.0
  residual_floor: 0.005    # m
  max_range: 4.0           # m
  label_normal_tolerance: 0.25    # rad: safe ground within 14 deg of vertical, walls within 14 deg of horizontal
  match_unknown: false            # unknown-label nodes (a third of them on rough ground) are not matched
  ground_constrains_horizontal: false  # safe ground fixes z, roll, pitch; x, y, yaw come from walls and obstacles
odometry:
  stance_force: 10.0       # N
  use_touch_switch: false
  weight_by_force: true
  rolling_contact: true
  slip_velocity: 0.05      # m/s from the inertial prediction (0: no rejection)
  inertial_bridge_time: 0.1  # s
  heading_time_constant: 1.0  # s, until the gyro is calibrated
  # Standing still (four legs in stance, joints and gyro slow) the gyro reads its bias; after 1 s
  # of it the heading follows the corrected gyro, pulled to the AHRS over 300 s only (the
  # behaviour stands 2 s at the start for it).
  still_angular_rate: 0.05     # rad/s
  still_joint_velocity: 0.05   # rad/s
  gyro_calibration_time: 1.0   # s
  gyro_bias_time_constant: 60.0  # s
  calibrated_heading_time_constant: 300.0  # s
  max_dt: 0.1              # s
  longitudinal_variance_per_metre: 4.0e-4  # m^2 per m
  lateral_variance_per_metre: 4.0e-4       # m^2 per m
  vertical_variance_per_metre: 1.0e-4      # m^2 per m
  yaw_variance_per_radian: 1.0e-3          # rad^2 per rad
  yaw_variance_per_second: 1.0e-6          # rad^2 per s
  tilt_variance: 1.0e-4                    # rad^2
  unsupported_variance_rate: 0.01          # m^2 per s
  linear_velocity_variance: 0.0025         # (m/s)^2
  angular_velocity_variance: 1.0e-4        # (rad/s)^2
