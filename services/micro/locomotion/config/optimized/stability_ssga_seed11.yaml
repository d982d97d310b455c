# Produced by felis optimize (tools/optimize, SPEC 6.5): slow walking on rough ground and the flat walk, over the musculoskeletal layer (App. B)
# command: /work/runs/bin/felis-opt optimize stability --base-params base_fplus.yaml --population 32 --generations 15 --threads 1 --seed 11 --mutation-sigma 0.15 --out /work/runs/opt/stability_s11.yaml --resume
# problem: stability
# algorithm: ssga (population 32, batch 8, tournament 3, crossover blx rate 0.9, mutation rate 0.0434783 sigma 0.15)
# seed: 11
# generations: 15
# evaluations: 480
# best_fitness: 0.22759772272788292
# base_params: base_fplus.yaml
# workers: 1, wall seconds 548.532, host vm
# finished: 2026-12-14T01:17:58Z
rhythm:
  tau: 1.2
  T: 1.0
  b: 1.5
  tau_f: 12.0
  literal_v_term: false
  alpha0: [3.45, 3.45, 3.45, 3.45]
  w_rg: [0.0, 1.8, 0.0, 0.6, 1.8, 0.0, 0.6, 0.0, 0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 1.8, 0.0]
  w_fr: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  w_sr: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  w_ns: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  nociceptor_form: "additive"
  mu_hl: 1.676
  lambda_hl: 2.0
  eta_hl: 2.0
  mu_fl: 0.501
  lambda_fl: 2.04
  eta_fl: 1.0
  theta: 0.1
  gamma_ref: 0.2
  R: 12.5
  dt: 0.005
  max_substep: 0.005
  r: []
pattern:
  phi_fore: [0.034, 12.0, 12.0, 0.034]
  psi_fore: [20.0, 10.0, 10.0, 20.0]
  phi_hind: [0.034, 0.23, 0.23, 0.034]
  psi_hind: [13.234, 29.756, 29.756, 13.234]
  spikes_per_unit: 18.35284343353581
reflex:
  hind:
    s0: [0.01, 0.01, 0.01, 0.01]
    g_bfa_f: 3.59409797953074
    g_bfa_l: 1080.0
    g_ip_f: 3.455
    g_ip_l: 1080.0
    l_off_bfa: 0.000247
    c_bfp_st: 0.5065055702317194
    g_bfp_f_st: 0.07844311055170047
    g_va_f: 4.485193186237797
    g_va_fplus: 1.4812382088947005
    g_bfa_y: 1.0
    g_bfa_ls: 238.2
    g_ip_y: 0.5951598871633466
    g_ip_ls: 238.2
    l_off_ip: 0.000247
    g_va_y: 0.7385580483622249
    c_va: 0.14175596640124624
    g_bfp_y: 0.3111534230623588
    c_bfp: 0.199
    g_bfp_f_sw: 0.379
  fore:
    s0: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01]
    g_sf_f: 6.0027793970053
    g_sf_l: 50.2
    l_off_sf: 7.3e-05
    g_sf_fa: 2.788514023343605
    g_se_f: 255.199
    g_se_l: 50.2
    c_ee: 0.5827036671386611
    g_wf_f: 1.0
    c_wf: 0.2058
    g_sf_y: 0.009
    g_sf_ls: 569.6
    g_se_y: 0.009
    g_ee_y: 0.35445651605238054
    g_ee_l: 543.8
    g_ef_y: 0.22405978936608364
    g_ef_l: 543.8
    l_off_ef: 0.001085
    g_we_y: 0.017
    g_wf_y: 0.017
  length_scale: 0.05
muscles:
  hind:
    ip:
      f_max: 120.0
      l_opt: 0.06729704213067157
      l_slack: 0.05
      v_max: 12.0
      r_hip: -0.03
      r_knee: 0.0
    bfa:
      f_max: 200.0
      l_opt: 0.06729704213067157
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.03
      r_knee: 0.0
    bfp:
      f_max: 150.0
      l_opt: 0.06729704213067157
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.02
      r_knee: 0.00022083317109606015
    va:
      f_max: 200.0
      l_opt: 0.06729704213067157
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: -0.03
  fore:
    sf:
      f_max: 200.0
      l_opt: 0.062095871818236954
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.03
      r_knee: 0.0
    se:
      f_max: 120.0
      l_opt: 0.062095871818236954
      l_slack: 0.05
      v_max: 12.0
      r_hip: -0.03
      r_knee: 0.0
    ee:
      f_max: 200.0
      l_opt: 0.062095871818236954
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: -0.03
    ef:
      f_max: 120.0
      l_opt: 0.062095871818236954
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
max_swing_time: 0.2654500549498203
turn_gain: 0.2
turn_kp: 0.3
turn_ki: 0.6
turn_integral_limit: 1.0
body_weight: 0.0
load_share: 0.38440080315401703
load_filter_time: 0.009113300001197172
reference_stiffness: 0.0
goal_stiffness: 14.80065344702746
goal_damping: 0.030022649284230075
# Added later: this file predates the speed schedule (README reading 16); off, it means what it did.
speed_schedule:
  s_base: 0.0
  s_fast: 0.0  # added after the run: it predates the fast knot (README reading 19)
