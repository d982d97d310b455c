# Produced by felis optimize (tools/optimize, SPEC 6.5): the gait order of Th. Fig. 3.15 over one S_STIM ramp, over r_1..r_23 and the G_STIM shape
# command: /work/runs/bin/felis-opt optimize sweep --sweep-scenario /work/runs/opt/gait_sweep_literal.yaml --sweep-swing-only --sweep-repeats 2 --sweep-quiet-below 1.0 --population 24 --generations 7 --threads 2 --seed 44 --out /work/runs/opt/sweep_s44.yaml --resume
# problem: sweep
# algorithm: ssga (population 24, batch 6, tournament 3, crossover blx rate 0.9, mutation rate 0.0833333 sigma 0.1)
# seed: 44
# generations: 8
# evaluations: 192
# best_fitness: 0.83777454589139988
# base_params: (built-in defaults)
# workers: 2, wall seconds 337.982, host vm
# finished: 2026-12-14T04:38:03Z
rhythm:
  tau: 1.2
  T: 1.0
  b: 1.5
  tau_f: 12.0
  literal_v_term: false
  alpha0: [3.45, 3.45, 3.45, 3.45]
  w_rg: [0.0, 1.8, 0.0, 0.6, 1.8, 0.0, 0.6, 0.0, 0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 1.8, 0.0]
  w_fr: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  w_sr: [-0.028610363114556447, -0.0745221166193557, -0.0745221166193557, -0.028610363114556447, -1.4966863040675582, 0.49987875876414634, 0.49987875876414634, -1.4966863040675582, 0.06023915270694791, -1.541725688797995, -1.541725688797995, 0.06023915270694791, -0.8483489237189874, 0.5569180142042769, 0.5569180142042769, -0.8483489237189874]
  w_ns: [0.12104893406966669, -1.911010547533093, 1.0290207929174975, -0.05217641819810709, -0.9394182378288838, -0.7478702494082818, -2.359864474187197, 0.5857848024269439, 1.4603820581530669, 0.31431724302599207, -1.5755481987119777, 2.7876487285526874, 0.5885245843019666, -0.18218605054097314, -0.24635177715419854, 1.8693056186026054]
  nociceptor_form: "additive"
  mu_hl: 1.676
  lambda_hl: 1.3590674069387052
  eta_hl: 6.699011841731184
  mu_fl: 0.501
  lambda_fl: 1.4154417828655304
  eta_fl: 5.7290290681277645
  nociceptor_lambda_hl: 1.4679261580485343
  nociceptor_eta_hl: 5.127266243704505
  nociceptor_lambda_fl: 5.679887336162264
  nociceptor_eta_fl: 0.2869070587612056
  theta: 0.1
  gamma_ref: 0.2
  R: 12.5
  dt: 0.005
  max_substep: 0.005
  r: [4.0, 0.0, 1.8, 0.6, 0.6, 0.0, 1.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.028610363114556447, -1.4966863040675582, 0.06023915270694791, -0.8483489237189874, -0.0745221166193557, 0.49987875876414634, -1.541725688797995, 0.5569180142042769]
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
turn_gain_injured: 0.20451447146392876
turn_kp_injured: 0.23981069929774199
turn_ki_injured: 0.6228602497083711
turn_integral_limit: 1.0
body_weight: 0.0
load_share: 0.384401
load_filter_time: 0.0091133
reference_stiffness: 0.0
goal_stiffness: 15.2926
goal_damping: 0.00355483
speed_schedule:
  s_crawl: 0.0  # added after the run: these files predate the crawl knot (README reading 18)
  s_slow: 0.5
  s_base: 1.0
  s_fast: 0.0  # added after the run: it predates the fast knot (README reading 19)
  slow:
    pattern:
      spikes_per_unit: 19.663579608272467
    reflex:
      hind:
        g_bfa_f: 1.8142239396291069
        c_bfp_st: 0.8567003281981848
        g_bfp_f_st: 0.38540771394168094
        g_va_f: 1.0467983042876208
        g_va_fplus: 1.7595668417445016
        g_ip_y: 0.19260193612442103
        g_va_y: 1.4947164801701804
        c_va: 0.3439340251933561
        g_bfp_y: 0.3095936058389093
      fore:
        g_sf_f: 1.6567478372108062
        g_sf_fa: 3.7074087132695754
        c_ee: 0.3508275177363215
        g_ee_y: 0.4275269549370386
        g_ef_y: 0.24621816733946897
    muscles:
      hind:
        ip:
          l_opt: 0.07531338834904913
        bfa:
          l_opt: 0.07531338834904913
        bfp:
          l_opt: 0.07531338834904913
          r_knee: 0.018469333557362955
        va:
          l_opt: 0.07531338834904913
      fore:
        sf:
          l_opt: 0.04958215877895168
        se:
          l_opt: 0.04958215877895168
        ee:
          l_opt: 0.04958215877895168
        ef:
          l_opt: 0.04958215877895168
    max_swing_time: 0.44652471981044656
    load_share: 0.48927597823305197
    load_filter_time: 0.04867667860747865
    goal_stiffness: 16.702078530579467
    goal_damping: 0.29586177004543757
    turn_kp: 0.3
    turn_ki: 0.6
