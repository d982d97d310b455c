# Produced by felis optimize (tools/optimize, SPEC 6.5): the gait order of Th. Fig. 3.15 over one S_STIM ramp, over r_1..r_23 and the G_STIM shape
# command: /work/runs/bin/felis-opt optimize sweep --base-params injury_s23.yaml --sweep-swing-only --sweep-guard-seconds 30 --population 24 --generations 22 --threads 1 --seed 31 --mutation-sigma 0.15 --out /work/runs/opt/sweep_s31.yaml --resume
# problem: sweep
# algorithm: ssga (population 24, batch 6, tournament 3, crossover blx rate 0.9, mutation rate 0.0833333 sigma 0.15)
# seed: 31
# generations: 22
# evaluations: 528
# best_fitness: 0.70884196635960262
# base_params: injury_s23.yaml
# workers: 1, wall seconds 761.941, host vm
# finished: 2026-12-14T01:29:22Z
rhythm:
  tau: 1.2
  T: 1.0
  b: 1.5
  tau_f: 12.0
  literal_v_term: false
  alpha0: [3.45, 3.45, 3.45, 3.45]
  w_rg: [0.0, 1.8, 0.0, 0.6, 1.8, 0.0, 0.6, 0.0, 0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 1.8, 0.0]
  w_fr: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  w_sr: [-1.1301916724198302, 1.822150842179589, 1.822150842179589, -1.1301916724198302, 1.3056865116663319, -1.4432363536068449, -1.4432363536068449, 1.3056865116663319, -0.9336593424670172, -0.5897518898628228, -0.5897518898628228, -0.9336593424670172, 0.49064352608270156, -1.6598002039222426, -1.6598002039222426, 0.49064352608270156]
  w_ns: [0.004267846347673787, 1.26931, 0.7946024437726903, 1.94404, -1.8040787295842953, -0.0206634, 1.40269, 1.1942971736644934, 1.2161256947593246, -0.26684985276560563, 0.378707, 2.66528, -1.7853774147735055, 0.271356, -1.3578575372275388, 0.593099]
  nociceptor_form: "additive"
  mu_hl: 1.676
  lambda_hl: 2.282388181243155
  eta_hl: 2.831267145165408
  mu_fl: 0.501
  lambda_fl: 3.915472733733206
  eta_fl: 0.8779424826453051
  theta: 0.1
  gamma_ref: 0.2
  R: 12.5
  dt: 0.005
  max_substep: 0.005
  r: [4.0, 0.0, 1.8, 0.6, 0.6, 0.0, 1.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.1301916724198302, 1.3056865116663319, -0.9336593424670172, 0.49064352608270156, 1.822150842179589, -1.4432363536068449, -0.5897518898628228, -1.6598002039222426]
pattern:
  phi_fore: [0.034, 12.0, 12.0, 0.034]
  psi_fore: [20.0, 10.0, 10.0, 20.0]
  phi_hind: [0.034, 0.23, 0.23, 0.034]
  psi_hind: [13.234, 29.756, 29.756, 13.234]
  spikes_per_unit: 18.3528
reflex:
  hind:
    s0: [0.01, 0.01, 0.01, 0.01]
    g_bfa_f: 3.73885
    g_bfa_l: 1080.0
    g_ip_f: 3.455
    g_ip_l: 1080.0
    l_off_bfa: 0.000247
    c_bfp_st: 0.506506
    g_bfp_f_st: 0.0983656
    g_va_f: 4.32488
    g_va_fplus: 1.53586
    g_bfa_y: 1.0
    g_bfa_ls: 238.2
    g_ip_y: 0.641521
    g_ip_ls: 238.2
    l_off_ip: 0.000247
    g_va_y: 0.738558
    c_va: 0.141756
    g_bfp_y: 0.313156
    c_bfp: 0.199
    g_bfp_f_sw: 0.379
  fore:
    s0: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01]
    g_sf_f: 6.00278
    g_sf_l: 50.2
    l_off_sf: 7.3e-05
    g_sf_fa: 2.78851
    g_se_f: 255.199
    g_se_l: 50.2
    c_ee: 0.582704
    g_wf_f: 1.0
    c_wf: 0.2058
    g_sf_y: 0.009
    g_sf_ls: 569.6
    g_se_y: 0.009
    g_ee_y: 0.354457
    g_ee_l: 543.8
    g_ef_y: 0.22406
    g_ef_l: 543.8
    l_off_ef: 0.001085
    g_we_y: 0.017
    g_wf_y: 0.017
  length_scale: 0.05
muscles:
  hind:
    ip:
      f_max: 120.0
      l_opt: 0.0702041
      l_slack: 0.05
      v_max: 12.0
      r_hip: -0.03
      r_knee: 0.0
    bfa:
      f_max: 200.0
      l_opt: 0.0702041
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.03
      r_knee: 0.0
    bfp:
      f_max: 150.0
      l_opt: 0.0702041
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.02
      r_knee: 0.000220833
    va:
      f_max: 200.0
      l_opt: 0.0702041
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: -0.03
  fore:
    sf:
      f_max: 200.0
      l_opt: 0.052855
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.03
      r_knee: 0.0
    se:
      f_max: 120.0
      l_opt: 0.052855
      l_slack: 0.05
      v_max: 12.0
      r_hip: -0.03
      r_knee: 0.0
    ee:
      f_max: 200.0
      l_opt: 0.052855
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: -0.03
    ef:
      f_max: 120.0
      l_opt: 0.052855
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: 0.03
    we:
      f_max: 60.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: 0.0
    wf:
      f_max: 60.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: 0.0
  substeps: 2
servo_reference: "posture"
posture: "stand"
touchdown_force: 2.0
min_swing_time: 0.08
swing_release: 0.5
max_swing_time: 0.26545
turn_gain: 0.2
turn_kp: 0.3
turn_ki: 0.6
turn_integral_limit: 1.0
body_weight: 0.0
load_share: 0.384401
load_filter_time: 0.0091133
reference_stiffness: 0.0
goal_stiffness: 15.2926
goal_damping: 0.00355483
# Added later: this file predates the speed schedule (README reading 16); off, it means what it did.
speed_schedule:
  s_base: 0.0
  s_fast: 0.0  # added after the run: it predates the fast knot (README reading 19)
