# Locomotion core parameters (felis::locomotion::load_locomotion_params): the defaults of
# locomotion_param_schema(), with units, docs and sources in README.md. w_* are row-major 4x4
# [receiver RG i][sender leg j], legs lf, rf, lh, rh. rhythm.r (23 values, Th. Table 3.2)
# replaces w_rg, w_fr, w_sr when non-empty. tests/services/micro/locomotion checks that this file
# equals the built-in defaults.
rhythm:
  tau: 1.2
  T: 1.0
  b: 1.5
  tau_f: 6.0
  literal_v_term: false
  alpha0: [3.45, 3.45, 3.45, 3.45]
  w_rg: [0.0, 1.8, 0.0, 0.6, 1.8, 0.0, 0.6, 0.0, 0.6, 0.0, 0.0, 1.8, 0.0, 0.6, 1.8, 0.0]
  w_fr: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  w_sr: [0.2555951899101814, 1.067956540517263, 1.067956540517263, 0.2555951899101814, -1.4339835696288605, 1.1889713427379367, 1.1889713427379367, -1.4339835696288605, -1.484326111059126, -0.216030630496013, -0.216030630496013, -1.484326111059126, -1.289056875379969, 0.40053237519203766, 0.40053237519203766, -1.289056875379969]
  w_ns: [-0.17321334100522792, -1.5295473018583594, 0.5428502102857724, -0.10869104978439725, -1.5549335511877294, -1.046285891431801, 0.6786368226227149, 0.1947028016064014, 1.458366426470343, 0.9727235222627959, 0.0940518573879745, 2.2560039592461467, -0.9713171878576174, -0.35503087478858486, -0.8765450208958535, -1.009355026950419]
  nociceptor_form: "additive"
  mu_hl: 1.676
  lambda_hl: 0.6488512270125629
  eta_hl: 6.530440425601987
  mu_fl: 0.501
  lambda_fl: 0.8973574841483659
  eta_fl: 5.969745959470518
  nociceptor_lambda_hl: 0.6194023252822014
  nociceptor_eta_hl: 5.473437918089637
  nociceptor_lambda_fl: 4.588553969065007
  nociceptor_eta_fl: 1.0773466303432817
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
coronal_gain: 0.08
turn_kp: 0.3
turn_ki: 0.6
turn_integral_limit: 1.0
turn_gain_injured: 0.053368317925248626
turn_kp_injured: 0.21803011227342195
turn_ki_injured: 0.5650484281268529
body_weight: 0.0
load_share: 0.384401
load_filter_time: 0.0091133
reference_stiffness: 0.0
goal_stiffness: 15.2926
goal_damping: 0.00355483
# Speed scheduling (README readings 16, 18, 19): at S_STIM <= s_crawl the crawl values below hold
# (optimized/crawl_ssga_seed62.yaml, slow walking at a 2 s stride), at s_slow the slow values
# (optimized/stability_ssga_seed13.yaml, slow walking on rough ground), at s_base the keys above,
# at S_STIM >= s_fast the fast values (optimized/sweep_fast_ssga_seed68.yaml, the gait sequence
# of the thesis's ramp), piecewise linearly between; s_base 0 turns the schedule
# off, s_crawl 0 the crawl knot, s_fast 0 the fast knot.
speed_schedule:
  s_crawl: 0.5
  s_slow: 1.0
  s_base: 2.0
  s_fast: 2.5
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
  crawl:
    pattern:
      spikes_per_unit: 30.12440531424003
    reflex:
      hind:
        g_bfa_f: 3.1744082165638376
        c_bfp_st: 0.020582560015156348
        g_bfp_f_st: 0.6079374355476347
        g_va_f: 1.1004020262863037
        g_va_fplus: 0.7219249640053699
        g_ip_y: 0.6062458599318952
        g_va_y: 0.38572295184280847
        c_va: 0.41562745718853
        g_bfp_y: 0.918697897003837
      fore:
        g_sf_f: 2.432312206662318
        g_sf_fa: 2.853738716287873
        c_ee: 0.27076791740980055
        g_ee_y: 0.2870108347610795
        g_ef_y: 0.08624575457049206
    muscles:
      hind:
        ip:
          l_opt: 0.07899107805512354
        bfa:
          l_opt: 0.07899107805512354
        bfp:
          l_opt: 0.07899107805512354
          r_knee: 0.01866774349443922
        va:
          l_opt: 0.07899107805512354
      fore:
        sf:
          l_opt: 0.05537775504796141
        se:
          l_opt: 0.05537775504796141
        ee:
          l_opt: 0.05537775504796141
        ef:
          l_opt: 0.05537775504796141
    max_swing_time: 0.4575392415649875
    load_share: 0.25328322364225836
    load_filter_time: 0.009115655286428322
    goal_stiffness: 12.261253509002731
    goal_damping: 0.2860999877384872
    turn_kp: 0.3
    turn_ki: 0.6
  fast:
    pattern:
      spikes_per_unit: 10.473952784190876
    reflex:
      hind:
        g_bfa_f: 1.23352235279798
        c_bfp_st: 0.5370961610333091
        g_bfp_f_st: 4.575719998313281
        g_va_f: 0.9388375081622439
        g_va_fplus: 1.3093652866024437
        g_ip_y: 0.580927707769443
        g_va_y: 0.3109890318519727
        c_va: 0.21013615558652612
        g_bfp_y: 0.33497105910315533
      fore:
        g_sf_f: 8.430934451588543
        g_sf_fa: 2.1075574589468613
        c_ee: 0.4722130489097909
        g_ee_y: 0.48266790699633816
        g_ef_y: 0.4216119170317356
    muscles:
      hind:
        ip:
          l_opt: 0.0742733392860969
        bfa:
          l_opt: 0.0742733392860969
        bfp:
          l_opt: 0.0742733392860969
          r_knee: 0.026343300621748028
        va:
          l_opt: 0.0742733392860969
      fore:
        sf:
          l_opt: 0.033605382280409477
        se:
          l_opt: 0.033605382280409477
        ee:
          l_opt: 0.033605382280409477
        ef:
          l_opt: 0.033605382280409477
    max_swing_time: 0.2701456972667729
    load_share: 0.38850497344367235
    load_filter_time: 0.011394421223599708
    goal_stiffness: 4.255602445204421
    goal_damping: 0.017937145972448706
    turn_kp: 0.3
    turn_ki: 0.6
