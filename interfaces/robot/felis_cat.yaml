# felis_cat: the cat-like quadruped of Th. App. A, the one robot description that the simulation,
# the HAL and the controllers read (loader: interfaces/robot, felis::robot::load_robot_description).
#
# Conventions (checked by the loader and by tests/interfaces/robot):
#   frames   REP-103: x forward, y left, z up. Base link `torso`, origin at the centre of the
#            0.60 x 0.25 x 0.30 m torso box (Th. A.1). Every link frame is parallel to the torso
#            frame when all joints are at 0; `origin` is the joint frame in the parent link frame,
#            `axis` the rotation axis in the joint frame (= child link frame).
#   units    SI: m, kg, kg m^2, rad, rad/s, N m, s. Inertias are about the link's COM.
#   legs     lf, rf, lh, rh = left/right fore/hind. Joint names <leg>_<role>, roles hip_y, hip_x,
#            hip_z, knee (Th. Table A.1) and claw (Th. A.1.3); the loader builds the per-leg view
#            from these names, so nothing else needs joint indices.
#   mirror   right legs are the mirror image of left legs (y -> -y): their axes are mirrored as
#            pseudo-vectors (x and z components negated), so equal joint angles on both sides give
#            mirror-symmetric postures (a gait needs no per-side sign flips).
#
# Leg kinematics = the DH Table A.1 (standard DH, T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),
# theta_i = theta0_i + q_i), with the DH base frame at the hip_y joint rotated by Rx(-pi/2) in the
# torso (z0 = torso y, x0 = torso x):
#   hip_y  alpha pi/2,  a 20 mm, d 35 mm,  theta0 pi/2    -> axis +y at the hip mount
#   hip_x  alpha -pi/2, a 0,     d 0,      theta0 -pi/2   -> axis +x, 35 mm out, 20 mm down
#   hip_z  alpha -pi/2, a 25 mm, d 145 mm, theta0 -pi/2   -> axis -z (along the femur)
#   knee   alpha 0,     a 172 mm, d 0,     theta0 -pi/2   -> axis -y, 145 mm down, 25 mm forward
#   foot   sphere centre 172 mm below the knee (DH a_4; the text of Th. A.1.1 gives the tibia as 175 mm),
#          20 mm radius
# At q = 0 the leg hangs straight down; tests/interfaces/robot checks this chain against the DH
# formula for random angles. Positive hip_y swings the foot backward, positive knee folds the
# tibia forward: both limbs bend with the joint pointing backward (cat elbow / the robot's
# integrated hind ankle, Th. A.1.1).
#
# Servo assignment (Th. A.3: 12 MX-106, 4 MX-64, 7 MX-28 on 16 leg joints, 4 claws, neck, 2 LRF):
#   MX-106 (12)  hip_y, hip_x, knee of every leg: the joints that carry the body weight
#   MX-64  (4)   hip_z of every leg: femur rotation, lightly loaded
#   MX-28  (7)   4 claws (Th. A.1.3: "moved by a low-torque servomotor"), neck pitch (Th. A.2.1:
#                one actuator in the sagittal plane), 2 LRF tilt (Th. A.2.2: "attached to a
#                Dynamixel MX-28")
# Dynamixel ids: legs 1-16 (lf, rf, lh, rh; hip_y, hip_x, hip_z, knee), claws 17-20, neck 21,
# LRF tilt 22-23. raw = 2048 + direction * (q - offset) * 4096 / (2 pi).
#
# Mass budget (total 6.05 kg, Th. 5: "6 kg"): servos at e-manual weights (MX-106 153 g, MX-64
# 126 g, MX-28 72 g) are counted in the link that carries the servo housing; batteries (2 x 4S
# 2700 mAh in the torso, 4S 2200 mAh in the head, Th. A.3), NUC, IMU, hub and PLA shell in the
# torso; each URG-04LX (160 g) with its bracket in its tilt link.

schema: felis.robot/1
name: felis_cat
base_link: torso

servo_models:
  # Figures at 12 V from the ROBOTIS e-manual pages of the protocol-2.0 firmware models:
  #   https://emanual.robotis.com/docs/en/dxl/mx/mx-106-2/  stall 8.4 N m, 5.2 A, no load 45 rpm
  #   https://emanual.robotis.com/docs/en/dxl/mx/mx-64-2/   stall 6.0 N m, 4.1 A, no load 63 rpm
  #   https://emanual.robotis.com/docs/en/dxl/mx/mx-28-2/   stall 2.5 N m, 1.4 A, no load 55 rpm
  # Gear ratios 225:1, 200:1, 193:1 (same pages). Position controller defaults from the control
  # table (P 850, I 0, D 0; KPP = P / 128 per pulse of error, output in PWM units, 885 = 100 %).
  # rotor_inertia is the rotor's inertia reflected to the output (N^2 J_rotor); the e-manual does
  # not give J_rotor: these are estimates for coreless motors of this size (0.2-0.8 g cm^2) and
  # should be replaced by identified values. Frictions are gear-train estimates.
  MX-106:
    stall_torque: 8.4          # N m
    stall_current: 5.2         # A
    no_load_speed: 4.712       # rad/s (45 rpm)
    voltage: 12.0
    gear_ratio: 225
    rotor_inertia: 4.0e-3      # kg m^2
    viscous_friction: 0.02     # N m s/rad
    coulomb_friction: 0.08     # N m
    mass: 0.153
    resolution: 4096
    pwm_limit: 885
    position_p_gain: 850
    position_i_gain: 0
    position_d_gain: 0
    reference: "https://emanual.robotis.com/docs/en/dxl/mx/mx-106-2/"
  MX-64:
    stall_torque: 6.0
    stall_current: 4.1
    no_load_speed: 6.597       # rad/s (63 rpm)
    voltage: 12.0
    gear_ratio: 200
    rotor_inertia: 2.0e-3
    viscous_friction: 0.015
    coulomb_friction: 0.06
    mass: 0.126
    resolution: 4096
    pwm_limit: 885
    position_p_gain: 850
    position_i_gain: 0
    position_d_gain: 0
    reference: "https://emanual.robotis.com/docs/en/dxl/mx/mx-64-2/"
  MX-28:
    stall_torque: 2.5
    stall_current: 1.4
    no_load_speed: 5.760       # rad/s (55 rpm)
    voltage: 12.0
    gear_ratio: 193
    rotor_inertia: 8.0e-4
    viscous_friction: 0.01
    coulomb_friction: 0.03
    mass: 0.072
    resolution: 4096
    pwm_limit: 885
    position_p_gain: 850
    position_i_gain: 0
    position_d_gain: 0
    reference: "https://emanual.robotis.com/docs/en/dxl/mx/mx-28-2/"

links:
  # com in the link frame; inertia about the com: [ixx, iyy, izz, ixy, ixz, iyz] or the solid
  # shape the link's mass is spread over ({box: [lx, ly, lz]} centred on the com).
  torso:
    mass: 2.50    # 4 hip_y MX-106, neck + 2 LRF-tilt MX-28, NUC, 2 batteries, IMU, hub, shell
    com: [-0.02, 0, 0]   # NUC, IMU and electronics in the rear part (Th. A.1.2)
    inertia: {box: [0.60, 0.25, 0.30]}
    box: [0.60, 0.25, 0.30]
  head:
    mass: 0.37    # PC battery, 4 pico flexx, housing
    com: [0.07, 0, 0]
    inertia: {box: [0.12, 0.14, 0.10]}
  lrf_left_link:
    mass: 0.18    # URG-04LX-UG01 160 g + bracket
    com: [0, 0, 0.01]
    inertia: {box: [0.05, 0.05, 0.07]}
  lrf_right_link:
    mass: 0.18
    com: [0, 0, 0.01]
    inertia: {box: [0.05, 0.05, 0.07]}
  lf_hip_y_link:
    mass: 0.183   # hip_x MX-106 + bracket
    com: [0, 0.030, -0.015]
    inertia: {box: [0.040, 0.046, 0.065]}
  lf_hip_x_link:
    mass: 0.156   # hip_z MX-64 + bracket
    com: [0, 0, -0.030]
    inertia: {box: [0.040, 0.041, 0.061]}
  lf_femur:
    mass: 0.213   # tube + knee MX-106 at the knee
    com: [0.012, 0, -0.100]
    inertia: {box: [0.045, 0.045, 0.120]}
  lf_tibia:
    mass: 0.142   # tube, claw MX-28, paw with hook, FSR and touch switch
    com: [0, 0, -0.110]
    inertia: {box: [0.030, 0.035, 0.172]}
  lf_claw_link:
    mass: 0.012
    com: [-0.015, 0, 0.002]
    inertia: {box: [0.030, 0.010, 0.010]}
  rf_hip_y_link:
    mass: 0.183   # hip_x MX-106 + bracket
    com: [0, -0.030, -0.015]
    inertia: {box: [0.040, 0.046, 0.065]}
  rf_hip_x_link:
    mass: 0.156   # hip_z MX-64 + bracket
    com: [0, 0, -0.030]
    inertia: {box: [0.040, 0.041, 0.061]}
  rf_femur:
    mass: 0.213   # tube + knee MX-106 at the knee
    com: [0.012, 0, -0.100]
    inertia: {box: [0.045, 0.045, 0.120]}
  rf_tibia:
    mass: 0.142   # tube, claw MX-28, paw with hook, FSR and touch switch
    com: [0, 0, -0.110]
    inertia: {box: [0.030, 0.035, 0.172]}
  rf_claw_link:
    mass: 0.012
    com: [-0.015, 0, 0.002]
    inertia: {box: [0.030, 0.010, 0.010]}
  lh_hip_y_link:
    mass: 0.183   # hip_x MX-106 + bracket
    com: [0, 0.030, -0.015]
    inertia: {box: [0.040, 0.046, 0.065]}
  lh_hip_x_link:
    mass: 0.156   # hip_z MX-64 + bracket
    com: [0, 0, -0.030]
    inertia: {box: [0.040, 0.041, 0.061]}
  lh_femur:
    mass: 0.213   # tube + knee MX-106 at the knee
    com: [0.012, 0, -0.100]
    inertia: {box: [0.045, 0.045, 0.120]}
  lh_tibia:
    mass: 0.142   # tube, claw MX-28, paw with hook, FSR and touch switch
    com: [0, 0, -0.110]
    inertia: {box: [0.030, 0.035, 0.172]}
  lh_claw_link:
    mass: 0.012
    com: [-0.015, 0, 0.002]
    inertia: {box: [0.030, 0.010, 0.010]}
  rh_hip_y_link:
    mass: 0.183   # hip_x MX-106 + bracket
    com: [0, -0.030, -0.015]
    inertia: {box: [0.040, 0.046, 0.065]}
  rh_hip_x_link:
    mass: 0.156   # hip_z MX-64 + bracket
    com: [0, 0, -0.030]
    inertia: {box: [0.040, 0.041, 0.061]}
  rh_femur:
    mass: 0.213   # tube + knee MX-106 at the knee
    com: [0.012, 0, -0.100]
    inertia: {box: [0.045, 0.045, 0.120]}
  rh_tibia:
    mass: 0.142   # tube, claw MX-28, paw with hook, FSR and touch switch
    com: [0, 0, -0.110]
    inertia: {box: [0.030, 0.035, 0.172]}
  rh_claw_link:
    mass: 0.012
    com: [-0.015, 0, 0.002]
    inertia: {box: [0.030, 0.010, 0.010]}

joints:
  lf_hip_y:
    parent: torso
    child: lf_hip_y_link
    origin: {xyz: [0.21, 0.085, -0.1], rpy: [0, 0, 0]}
    axis: [0, 1, 0]
    limits: [-1.4, 1.6]
    servo: MX-106
    dynamixel: {id: 1, direction: 1, offset: 0}
    group: leg
  lf_hip_x:
    parent: lf_hip_y_link
    child: lf_hip_x_link
    origin: {xyz: [0, 0.035, -0.02], rpy: [0, 0, 0]}
    axis: [1, 0, 0]
    limits: [-0.5, 0.7]
    servo: MX-106
    dynamixel: {id: 2, direction: 1, offset: 0}
    group: leg
  lf_hip_z:
    parent: lf_hip_x_link
    child: lf_femur
    origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
    axis: [0, 0, -1]
    limits: [-0.8, 0.8]
    servo: MX-64
    dynamixel: {id: 3, direction: 1, offset: 0}
    group: leg
  lf_knee:
    parent: lf_femur
    child: lf_tibia
    origin: {xyz: [0.025, 0, -0.145], rpy: [0, 0, 0]}
    axis: [0, -1, 0]
    limits: [-0.3, 2.5]
    servo: MX-106
    dynamixel: {id: 4, direction: 1, offset: 0}
    group: leg
  rf_hip_y:
    parent: torso
    child: rf_hip_y_link
    origin: {xyz: [0.21, -0.085, -0.1], rpy: [0, 0, 0]}
    axis: [0, 1, 0]
    limits: [-1.4, 1.6]
    servo: MX-106
    dynamixel: {id: 5, direction: -1, offset: 0}
    group: leg
  rf_hip_x:
    parent: rf_hip_y_link
    child: rf_hip_x_link
    origin: {xyz: [0, -0.035, -0.02], rpy: [0, 0, 0]}
    axis: [-1, 0, 0]
    limits: [-0.5, 0.7]
    servo: MX-106
    dynamixel: {id: 6, direction: -1, offset: 0}
    group: leg
  rf_hip_z:
    parent: rf_hip_x_link
    child: rf_femur
    origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
    axis: [0, 0, 1]
    limits: [-0.8, 0.8]
    servo: MX-64
    dynamixel: {id: 7, direction: -1, offset: 0}
    group: leg
  rf_knee:
    parent: rf_femur
    child: rf_tibia
    origin: {xyz: [0.025, 0, -0.145], rpy: [0, 0, 0]}
    axis: [0, -1, 0]
    limits: [-0.3, 2.5]
    servo: MX-106
    dynamixel: {id: 8, direction: -1, offset: 0}
    group: leg
  lh_hip_y:
    parent: torso
    child: lh_hip_y_link
    origin: {xyz: [-0.21, 0.085, -0.1], rpy: [0, 0, 0]}
    axis: [0, 1, 0]
    limits: [-1.4, 1.6]
    servo: MX-106
    dynamixel: {id: 9, direction: 1, offset: 0}
    group: leg
  lh_hip_x:
    parent: lh_hip_y_link
    child: lh_hip_x_link
    origin: {xyz: [0, 0.035, -0.02], rpy: [0, 0, 0]}
    axis: [1, 0, 0]
    limits: [-0.5, 0.7]
    servo: MX-106
    dynamixel: {id: 10, direction: 1, offset: 0}
    group: leg
  lh_hip_z:
    parent: lh_hip_x_link
    child: lh_femur
    origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
    axis: [0, 0, -1]
    limits: [-0.8, 0.8]
    servo: MX-64
    dynamixel: {id: 11, direction: 1, offset: 0}
    group: leg
  lh_knee:
    parent: lh_femur
    child: lh_tibia
    origin: {xyz: [0.025, 0, -0.145], rpy: [0, 0, 0]}
    axis: [0, -1, 0]
    limits: [-0.3, 2.5]
    servo: MX-106
    dynamixel: {id: 12, direction: 1, offset: 0}
    group: leg
  rh_hip_y:
    parent: torso
    child: rh_hip_y_link
    origin: {xyz: [-0.21, -0.085, -0.1], rpy: [0, 0, 0]}
    axis: [0, 1, 0]
    limits: [-1.4, 1.6]
    servo: MX-106
    dynamixel: {id: 13, direction: -1, offset: 0}
    group: leg
  rh_hip_x:
    parent: rh_hip_y_link
    child: rh_hip_x_link
    origin: {xyz: [0, -0.035, -0.02], rpy: [0, 0, 0]}
    axis: [-1, 0, 0]
    limits: [-0.5, 0.7]
    servo: MX-106
    dynamixel: {id: 14, direction: -1, offset: 0}
    group: leg
  rh_hip_z:
    parent: rh_hip_x_link
    child: rh_femur
    origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
    axis: [0, 0, 1]
    limits: [-0.8, 0.8]
    servo: MX-64
    dynamixel: {id: 15, direction: -1, offset: 0}
    group: leg
  rh_knee:
    parent: rh_femur
    child: rh_tibia
    origin: {xyz: [0.025, 0, -0.145], rpy: [0, 0, 0]}
    axis: [0, -1, 0]
    limits: [-0.3, 2.5]
    servo: MX-106
    dynamixel: {id: 16, direction: -1, offset: 0}
    group: leg
  lf_claw:
    parent: lf_tibia
    child: lf_claw_link
    origin: {xyz: [-0.02, 0, -0.14], rpy: [0, 0, 0]}
    axis: [0, -1, 0]
    limits: [0, 1.6]
    servo: MX-28
    dynamixel: {id: 17, direction: 1, offset: 0}
    group: claw
  rf_claw:
    parent: rf_tibia
    child: rf_claw_link
    origin: {xyz: [-0.02, 0, -0.14], rpy: [0, 0, 0]}
    axis: [0, -1, 0]
    limits: [0, 1.6]
    servo: MX-28
    dynamixel: {id: 18, direction: -1, offset: 0}
    group: claw
  lh_claw:
    parent: lh_tibia
    child: lh_claw_link
    origin: {xyz: [-0.02, 0, -0.14], rpy: [0, 0, 0]}
    axis: [0, -1, 0]
    limits: [0, 1.6]
    servo: MX-28
    dynamixel: {id: 19, direction: 1, offset: 0}
    group: claw
  rh_claw:
    parent: rh_tibia
    child: rh_claw_link
    origin: {xyz: [-0.02, 0, -0.14], rpy: [0, 0, 0]}
    axis: [0, -1, 0]
    limits: [0, 1.6]
    servo: MX-28
    dynamixel: {id: 20, direction: -1, offset: 0}
    group: claw
  neck_pitch:
    parent: torso
    child: head
    origin: {xyz: [0.3, 0, 0.08], rpy: [0, 0, 0]}
    axis: [0, 1, 0]
    limits: [-0.8, 0.6]
    servo: MX-28
    dynamixel: {id: 21, direction: 1, offset: 0}
    group: neck
  lrf_left_tilt:
    parent: torso
    child: lrf_left_link
    origin: {xyz: [0.2, 0.155, 0.08], rpy: [0, 0, 0]}
    axis: [1, 0, 0]
    limits: [-2.094, 2.094]
    servo: MX-28
    dynamixel: {id: 22, direction: 1, offset: 0}
    group: lrf_tilt
  lrf_right_tilt:
    parent: torso
    child: lrf_right_link
    origin: {xyz: [0.2, -0.155, 0.08], rpy: [0, 0, 0]}
    axis: [-1, 0, 0]
    limits: [-2.094, 2.094]
    servo: MX-28
    dynamixel: {id: 23, direction: -1, offset: 0}
    group: lrf_tilt

contact_material:
  # The robot's rubber-soled paws (and bumpers) on the ground; the ground's friction coefficients
  # come from the world. Normal: Hunt-Crossley fn = k d^e (1 + 1.5 c d'); tangential: a stiction
  # spring anchored where the contact started, sliding at mu fn (simulation/plant).
  stiffness: 4.0e5              # N/m^1.5: a quarter of the weight (15 N) at 1.1 mm
  exponent: 1.5
  dissipation: 1.0              # s/m
  tangential_stiffness: 2.0e4   # N/m
  tangential_damping: 40        # N s/m

contacts:
  # Spheres in link frames. foot: the rounded paw end (its force is what the foot sensor
  # measures); hook: the tip of the hook-shaped paw (Th. A.1.3); claw: the claw's tip; body:
  # bumpers so that a fallen or sagging robot rests on its torso, knees and head.
  lf_foot: {link: lf_tibia, center: [0, 0, -0.172], radius: 0.020, role: foot}
  lf_hook: {link: lf_tibia, center: [0.026, 0, -0.150], radius: 0.008, role: hook}
  lf_claw_tip: {link: lf_claw_link, center: [-0.030, 0, 0.004], radius: 0.005, role: claw}
  lf_knee_bumper: {link: lf_femur, center: [0.025, 0, -0.145], radius: 0.025, role: body}
  rf_foot: {link: rf_tibia, center: [0, 0, -0.172], radius: 0.020, role: foot}
  rf_hook: {link: rf_tibia, center: [0.026, 0, -0.150], radius: 0.008, role: hook}
  rf_claw_tip: {link: rf_claw_link, center: [-0.030, 0, 0.004], radius: 0.005, role: claw}
  rf_knee_bumper: {link: rf_femur, center: [0.025, 0, -0.145], radius: 0.025, role: body}
  lh_foot: {link: lh_tibia, center: [0, 0, -0.172], radius: 0.020, role: foot}
  lh_hook: {link: lh_tibia, center: [0.026, 0, -0.150], radius: 0.008, role: hook}
  lh_claw_tip: {link: lh_claw_link, center: [-0.030, 0, 0.004], radius: 0.005, role: claw}
  lh_knee_bumper: {link: lh_femur, center: [0.025, 0, -0.145], radius: 0.025, role: body}
  rh_foot: {link: rh_tibia, center: [0, 0, -0.172], radius: 0.020, role: foot}
  rh_hook: {link: rh_tibia, center: [0.026, 0, -0.150], radius: 0.008, role: hook}
  rh_claw_tip: {link: rh_claw_link, center: [-0.030, 0, 0.004], radius: 0.005, role: claw}
  rh_knee_bumper: {link: rh_femur, center: [0.025, 0, -0.145], radius: 0.025, role: body}
  torso_front_left_top: {link: torso, center: [0.27, 0.095, 0.12], radius: 0.030, role: body}
  torso_front_left_bottom: {link: torso, center: [0.27, 0.095, -0.12], radius: 0.030, role: body}
  torso_front_right_top: {link: torso, center: [0.27, -0.095, 0.12], radius: 0.030, role: body}
  torso_front_right_bottom: {link: torso, center: [0.27, -0.095, -0.12], radius: 0.030, role: body}
  torso_rear_left_top: {link: torso, center: [-0.27, 0.095, 0.12], radius: 0.030, role: body}
  torso_rear_left_bottom: {link: torso, center: [-0.27, 0.095, -0.12], radius: 0.030, role: body}
  torso_rear_right_top: {link: torso, center: [-0.27, -0.095, 0.12], radius: 0.030, role: body}
  torso_rear_right_bottom: {link: torso, center: [-0.27, -0.095, -0.12], radius: 0.030, role: body}
  head_bumper: {link: head, center: [0.07, 0, 0], radius: 0.060, role: body}

frames:
  # The quad ToF mount: the sensors sit in downward-facing slits of the head (Th. A.2.1).
  tof_array: {parent: head, xyz: [0.11, 0, -0.01], rpy: [0, 0.349, 0]}   # 20 deg down

sensors:
  imu: {parent: torso, xyz: [-0.18, 0, 0], rpy: [0, 0, 0], rate: 400, model: NG-IMU}  # Th. A.2, Table A.2
  tof:
    # Four CamBoard pico flexx (Th. Table A.3: 224 x 171 px, 62 x 45 deg, 0.1-4 m, <= 45 fps),
    # each rolled 90 deg (portrait: 62 deg vertical, 45 deg horizontal) and yawed by 60/20 deg
    # so that neighbours overlap by 5 deg: a 165 x 62 deg composite field of view.
    tof_left_outer:  {parent: tof_array, xyz: [0, 0.045, 0],  rpy: [1.5708, 0, 1.0472]}
    tof_left_inner:  {parent: tof_array, xyz: [0, 0.015, 0],  rpy: [1.5708, 0, 0.3491]}
    tof_right_inner: {parent: tof_array, xyz: [0, -0.015, 0], rpy: [1.5708, 0, -0.3491]}
    tof_right_outer: {parent: tof_array, xyz: [0, -0.045, 0], rpy: [1.5708, 0, -1.0472]}
  tof_model: {model: CamBoard pico flexx, width: 224, height: 171, fov_width: 1.0821, fov_height: 0.7854, range: [0.1, 4.0], max_rate: 45}
  lrf:
    # Two URG-04LX-UG01 (Th. Table A.4: 240 deg, 20-5600 mm, 100 ms per scan), each on an MX-28
    # tilting it about the torso's x axis; the tilt axes are mirrored, so equal tilt commands
    # sweep them counter-rotating (Th. A.2.2).
    lrf_left:  {parent: lrf_left_link,  xyz: [0, 0, 0.02], rpy: [0, 0, 0], tilt_joint: lrf_left_tilt}
    lrf_right: {parent: lrf_right_link, xyz: [0, 0, 0.02], rpy: [0, 0, 0], tilt_joint: lrf_right_tilt}
  lrf_model: {model: URG-04LX-UG01, fov: 4.1888, steps: 683, range: [0.02, 5.6], scan_period: 0.1}
  feet:
    # FSR between the upper and lower paw (force along the tibia), micro switch in the hook
    # cavity (Th. A.1.3), read by the ATmega8 foot sub-controller (Th. A.3).
    lf_foot_sensor: {contact: lf_foot, axis: [0, 0, 1], touch_center: [0.013, 0, -0.150], touch_radius: 0.010}
    rf_foot_sensor: {contact: rf_foot, axis: [0, 0, 1], touch_center: [0.013, 0, -0.150], touch_radius: 0.010}
    lh_foot_sensor: {contact: lh_foot, axis: [0, 0, 1], touch_center: [0.013, 0, -0.150], touch_radius: 0.010}
    rh_foot_sensor: {contact: rh_foot, axis: [0, 0, 1], touch_center: [0.013, 0, -0.150], touch_radius: 0.010}

postures:
  # Joints not listed are at 0.
  zero: {}
  stand:   # feet under the hips, torso centre about 0.41 m above the ground
    lf_hip_y: 0.68
    lf_knee: 1.25
    rf_hip_y: 0.68
    rf_knee: 1.25
    lh_hip_y: 0.68
    lh_knee: 1.25
    rh_hip_y: 0.68
    rh_knee: 1.25
