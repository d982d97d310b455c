# Produced by felis optimize (tools/optimize, SPEC 6.5): Eq. 3.21 over r_1..r_23 of Th. Table 3.2 (w_RG, w_FR, w_SR)
# command: /work/main/build/orchestration/cli/felis optimize gait --resume --generations 11 --threads 2 --out /work/runs/opt/gait_s1.yaml
# problem: gait
# algorithm: ssga (population 32, batch 8, tournament 3, crossover blx rate 0.9, mutation rate 0.0434783 sigma 0.1)
# seed: 1
# generations: 11
# evaluations: 352
# best_fitness: 2.5422877064810083
# base_params: (built-in defaults)
# workers: 2, wall seconds 317.916, host vm
# finished: 2026-12-13T22:35:18Z
rhythm:
  tau: 1.2
  T: 1.0
  b: 1.5
  tau_f: 12.0
  literal_v_term: false
  alpha0: [3.45, 3.45, 3.45, 3.45]
  w_rg: [0.0, 1.282412087541285, 0.2477170099770657, 2.6138414730186383, 0.4901975087275598, 0.0, 1.2371615902170388, 1.8838496728172252, 1.8838496728172252, 1.2371615902170388, 0.0, 0.4901975087275598, 2.6138414730186383, 0.2477170099770657, 1.282412087541285, 0.0]
  w_fr: [-0.5999265237904016, 0.06621644823419759, 0.06621644823419759, -0.5999265237904016, -1.7602051108637013, 1.5873033472711047, 1.5873033472711047, -1.7602051108637013, 1.0275789273580138, 0.4015343582327563, 0.4015343582327563, 1.0275789273580138, 1.6654873945010369, -1.0117899868105922, -1.0117899868105922, 1.6654873945010369]
  w_sr: [-0.7221851711260279, 0.23209217269726712, 0.23209217269726712, -0.7221851711260279, 1.7434637542271865, -1.8558492127690798, -1.8558492127690798, 1.7434637542271865, 0.5485301954108822, 1.294848355941852, 1.294848355941852, 0.5485301954108822, 0.39196743410942037, 0.18609039878193967, 0.18609039878193967, 0.39196743410942037]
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
  r: [3.0, 0.2477170099770657, 2.6138414730186383, 1.282412087541285, 1.8838496728172252, 0.4901975087275598, 1.2371615902170388, -0.5999265237904016, -1.7602051108637013, 1.0275789273580138, 1.6654873945010369, 0.06621644823419759, 1.5873033472711047, 0.4015343582327563, -1.0117899868105922, -0.7221851711260279, 1.7434637542271865, 0.5485301954108822, 0.39196743410942037, 0.23209217269726712, -1.8558492127690798, 1.294848355941852, 0.18609039878193967]
pattern:
  phi_fore: [0.034, 12.0, 12.0, 0.034]
  psi_fore: [20.0, 10.0, 10.0, 20.0]
  phi_hind: [0.034, 0.23, 0.23, 0.034]
  psi_hind: [13.234, 29.756, 29.756, 13.234]
  spikes_per_unit: 15.0
reflex:
  hind:
    s0: [0.01, 0.01, 0.01, 0.01]
    g_bfa_f: 3.455
    g_bfa_l: 1080.0
    g_ip_f: 3.455
    g_ip_l: 1080.0
    l_off_bfa: 0.000247
    c_bfp_st: 0.9846
    g_bfp_f_st: 3.51
    g_va_f: 3.51
    g_bfa_y: 1.0
    g_bfa_ls: 238.2
    g_ip_y: 1.0
    g_ip_ls: 238.2
    l_off_ip: 0.000247
    g_va_y: 0.836
    c_va: 0.161
    g_bfp_y: 0.242
    c_bfp: 0.199
    g_bfp_f_sw: 0.379
  fore:
    s0: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01]
    g_sf_f: 6.952
    g_sf_l: 50.2
    l_off_sf: 7.3e-05
    g_sf_fa: 2.02
    g_se_f: 255.199
    g_se_l: 50.2
    c_ee: 0.73
    g_wf_f: 1.0
    c_wf: 0.2058
    g_sf_y: 0.009
    g_sf_ls: 569.6
    g_se_y: 0.009
    g_ee_y: 0.017
    g_ee_l: 543.8
    g_ef_y: 0.017
    g_ef_l: 543.8
    l_off_ef: 0.001085
    g_we_y: 0.017
    g_wf_y: 0.017
  length_scale: 0.05
muscles:
  hind:
    ip:
      f_max: 120.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: -0.03
      r_knee: 0.0
    bfa:
      f_max: 200.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.03
      r_knee: 0.0
    bfp:
      f_max: 150.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.02
      r_knee: 0.025
    va:
      f_max: 200.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: -0.03
  fore:
    sf:
      f_max: 200.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.03
      r_knee: 0.0
    se:
      f_max: 120.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: -0.03
      r_knee: 0.0
    ee:
      f_max: 200.0
      l_opt: 0.08
      l_slack: 0.05
      v_max: 12.0
      r_hip: 0.0
      r_knee: -0.03
    ef:
      f_max: 120.0
      l_opt: 0.08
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
max_swing_time: 0.6
turn_gain: 0.2
turn_kp: 0.3
turn_ki: 0.6
turn_integral_limit: 1.0
body_weight: 0.0
load_share: 0.25
reference_stiffness: 0.0
goal_stiffness: 7.0
