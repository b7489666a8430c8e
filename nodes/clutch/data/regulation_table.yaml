# Drive-away regulation parameters, rows = pedal_rate_per_s, columns = pedal_level.
# Written by `python -m nodes.clutch.optimiser`; see meta for the cost and the run.
regulation_table:
  meta:
    cost: J = w_osc*p2p/100Nm + w_jerk*jerk/10m/s3 + w_slip*E/10kJ + w_time*t/1s +
      100*stall + 100*not_locked + 20*max(0, t - t_max)/1s (see nodes/clutch/metrics.py)
    weights:
      oscillation_per_100nm: 1.0
      jerk_per_10m_s3: 2.0
      slip_energy_per_10kj: 0.25
      engagement_time_per_s: 0.3
      stall_penalty: 100.0
      not_locked_penalty: 100.0
      time_limit_penalty_per_s: 20.0
    max_engagement_time_s: 3.0
    optimiser:
      method: scipy.optimize.differential_evolution (vectorized, deferred updating)
      pedal_levels:
      - 0.1
      - 0.2
      - 0.3
      - 0.4
      - 0.5
      - 0.6
      - 0.7
      - 0.8
      - 0.9
      - 1.0
      pedal_rates_per_s:
      - 0.5
      - 2.0
      - 8.0
      popsize: 10
      maxiter: 20
      window_s: 1.5
      seed: 1
    pedal_profile: ramp from 0 at pedal_rate_per_s to pedal_level, held; 1st gear,
      level road
    cells:
    - pedal_level: 0.1
      pedal_rate_per_s: 0.5
      cost: 2.5532
      engagement_time_s: 2.12
      oscillation_p2p_nm: 77.5948
      peak_jerk_m_s3: 5.1519
      slip_energy_j: 4434.5415
      stalled: false
    - pedal_level: 0.2
      pedal_rate_per_s: 0.5
      cost: 2.5731
      engagement_time_s: 2.07
      oscillation_p2p_nm: 80.9112
      peak_jerk_m_s3: 5.175
      slip_energy_j: 4318.9342
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 0.5
      cost: 1.7608
      engagement_time_s: 2.6
      oscillation_p2p_nm: 13.9087
      peak_jerk_m_s3: 3.5638
      slip_energy_j: 5159.9366
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 0.5
      cost: 1.7448
      engagement_time_s: 2.5
      oscillation_p2p_nm: 17.2424
      peak_jerk_m_s3: 3.4641
      slip_energy_j: 5181.8892
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 0.5
      cost: 1.6688
      engagement_time_s: 2.51
      oscillation_p2p_nm: 15.233
      peak_jerk_m_s3: 3.1967
      slip_energy_j: 4963.3428
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 0.5
      cost: 1.5459
      engagement_time_s: 2.23
      oscillation_p2p_nm: 11.3253
      peak_jerk_m_s3: 3.1967
      slip_energy_j: 4971.6458
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 0.5
      cost: 1.8192
      engagement_time_s: 2.42
      oscillation_p2p_nm: 25.2455
      peak_jerk_m_s3: 3.4295
      slip_energy_j: 6193.7908
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 0.5
      cost: 1.7581
      engagement_time_s: 2.73
      oscillation_p2p_nm: 7.4002
      peak_jerk_m_s3: 3.1967
      slip_energy_j: 9031.3276
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 0.5
      cost: 2.15
      engagement_time_s: 2.56
      oscillation_p2p_nm: 15.2931
      peak_jerk_m_s3: 5.0067
      slip_energy_j: 9108.6454
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 0.5
      cost: 2.5332
      engagement_time_s: 2.48
      oscillation_p2p_nm: 10.6621
      peak_jerk_m_s3: 7.2809
      slip_energy_j: 9056.6076
      stalled: false
    - pedal_level: 0.1
      pedal_rate_per_s: 2.0
      cost: 2.5332
      engagement_time_s: 2.11
      oscillation_p2p_nm: 76.6041
      peak_jerk_m_s3: 5.1189
      slip_energy_j: 4416.4338
      stalled: false
    - pedal_level: 0.2
      pedal_rate_per_s: 2.0
      cost: 2.6287
      engagement_time_s: 2.26
      oscillation_p2p_nm: 80.7068
      peak_jerk_m_s3: 5.1622
      slip_energy_j: 4446.2467
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 2.0
      cost: 2.4378
      engagement_time_s: 2.98
      oscillation_p2p_nm: 56.9096
      peak_jerk_m_s3: 3.547
      slip_energy_j: 10612.3749
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 2.0
      cost: 2.4818
      engagement_time_s: 2.74
      oscillation_p2p_nm: 21.679
      peak_jerk_m_s3: 4.8283
      slip_energy_j: 19092.2488
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 2.0
      cost: 3.1716
      engagement_time_s: 2.8
      oscillation_p2p_nm: 48.5014
      peak_jerk_m_s3: 5.2983
      slip_energy_j: 31476.2945
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 2.0
      cost: 3.4595
      engagement_time_s: 2.67
      oscillation_p2p_nm: 33.8326
      peak_jerk_m_s3: 6.7318
      slip_energy_j: 38952.9932
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 2.0
      cost: 3.99
      engagement_time_s: 2.98
      oscillation_p2p_nm: 44.699
      peak_jerk_m_s3: 5.9139
      slip_energy_j: 58650.7985
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 2.0
      cost: 4.4699
      engagement_time_s: 2.94
      oscillation_p2p_nm: 58.1323
      peak_jerk_m_s3: 6.7806
      slip_energy_j: 66017.6911
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 2.0
      cost: 4.4915
      engagement_time_s: 2.62
      oscillation_p2p_nm: 38.4459
      peak_jerk_m_s3: 8.3129
      slip_energy_j: 66339.6228
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 2.0
      cost: 4.6471
      engagement_time_s: 2.91
      oscillation_p2p_nm: 35.5496
      peak_jerk_m_s3: 7.4905
      slip_energy_j: 76819.5996
      stalled: false
    - pedal_level: 0.1
      pedal_rate_per_s: 8.0
      cost: 2.5475
      engagement_time_s: 2.1
      oscillation_p2p_nm: 76.1282
      peak_jerk_m_s3: 5.2299
      slip_energy_j: 4409.8702
      stalled: false
    - pedal_level: 0.2
      pedal_rate_per_s: 8.0
      cost: 2.6776
      engagement_time_s: 2.39
      oscillation_p2p_nm: 84.2864
      peak_jerk_m_s3: 5.0226
      slip_energy_j: 4527.3589
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 8.0
      cost: 2.258
      engagement_time_s: 3.0
      oscillation_p2p_nm: 42.8852
      peak_jerk_m_s3: 3.1316
      slip_energy_j: 12112.6821
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 8.0
      cost: 2.4552
      engagement_time_s: 2.77
      oscillation_p2p_nm: 14.5503
      peak_jerk_m_s3: 4.8038
      slip_energy_j: 20716.7056
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 8.0
      cost: 2.9302
      engagement_time_s: 2.8
      oscillation_p2p_nm: 22.7564
      peak_jerk_m_s3: 5.1395
      slip_energy_j: 33390.8736
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 8.0
      cost: 3.3102
      engagement_time_s: 2.6
      oscillation_p2p_nm: 20.755
      peak_jerk_m_s3: 6.3984
      slip_energy_j: 41718.3316
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 8.0
      cost: 4.0321
      engagement_time_s: 2.88
      oscillation_p2p_nm: 46.5588
      peak_jerk_m_s3: 6.1224
      slip_energy_j: 59119.5863
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 8.0
      cost: 4.2142
      engagement_time_s: 3.0
      oscillation_p2p_nm: 28.3301
      peak_jerk_m_s3: 6.542
      slip_energy_j: 68900.8467
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 8.0
      cost: 4.5014
      engagement_time_s: 2.52
      oscillation_p2p_nm: 43.2
      peak_jerk_m_s3: 8.0329
      slip_energy_j: 68273.8361
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 8.0
      cost: 4.6512
      engagement_time_s: 2.78
      oscillation_p2p_nm: 35.5632
      peak_jerk_m_s3: 7.5964
      slip_energy_j: 77690.8409
      stalled: false
  pedal_level:
  - 0.1
  - 0.2
  - 0.3
  - 0.4
  - 0.5
  - 0.6
  - 0.7
  - 0.8
  - 0.9
  - 1.0
  pedal_rate_per_s:
  - 0.5
  - 2.0
  - 8.0
  target_speed_rad_s:
  - - 86.66586
    - 85.046869
    - 97.27288
    - 98.645641
    - 89.523017
    - 88.04094
    - 139.4048
    - 231.039866
    - 234.831233
    - 231.032693
  - - 87.024277
    - 85.305498
    - 131.153226
    - 176.195147
    - 197.014006
    - 247.771877
    - 126.411816
    - 200.640803
    - 170.595685
    - 131.59646
  - - 257.698202
    - 85.380643
    - 182.66968
    - 182.003369
    - 217.074785
    - 211.679898
    - 188.640502
    - 159.13616
    - 103.634373
    - 117.635577
  speed_rise_time_s:
  - - 0.526333
    - 0.546057
    - 1.341628
    - 1.3367
    - 0.505867
    - 0.69618
    - 1.297924
    - 1.231618
    - 1.075452
    - 0.880267
  - - 0.322411
    - 0.583799
    - 0.722145
    - 0.825237
    - 0.700179
    - 1.362232
    - 1.494396
    - 1.161178
    - 0.747724
    - 1.406425
  - - 0.291332
    - 0.175418
    - 0.31601
    - 0.954245
    - 1.310445
    - 0.549857
    - 0.26884
    - 0.649297
    - 0.374311
    - 0.791833
  torque_rise_time_s:
  - - 0.128852
    - 0.147414
    - 0.82875
    - 0.723058
    - 2.419986
    - 1.788126
    - 0.975736
    - 1.005003
    - 0.737954
    - 0.157002
  - - 0.064827
    - 0.254617
    - 0.99323
    - 1.008672
    - 1.149448
    - 1.092655
    - 1.363091
    - 1.342767
    - 1.151281
    - 1.293989
  - - 1.662283
    - 0.55376
    - 1.005833
    - 1.045601
    - 1.190153
    - 1.147691
    - 1.305027
    - 1.379875
    - 1.182261
    - 1.271334
  lock_slip_rad_s:
  - - 39.972932
    - 50.810467
    - 69.381253
    - 88.451715
    - 28.913327
    - 27.321838
    - 14.022179
    - 22.695546
    - 25.421798
    - 26.994036
  - - 25.881216
    - 89.410246
    - 53.091416
    - 21.475903
    - 7.392212
    - 55.896538
    - 99.975891
    - 97.046679
    - 99.691354
    - 94.093082
  - - 68.1071
    - 32.856188
    - 63.655351
    - 5.408671
    - 11.990488
    - 36.703353
    - 97.863205
    - 96.99751
    - 99.458863
    - 94.684979
  lock_time_constant_s:
  - - 0.243602
    - 0.198461
    - 0.793775
    - 0.298952
    - 0.851367
    - 0.42107
    - 0.334533
    - 0.35295
    - 0.311392
    - 0.325436
  - - 0.261663
    - 0.201616
    - 0.797993
    - 0.275816
    - 0.724327
    - 0.246532
    - 0.736683
    - 0.482341
    - 0.213319
    - 0.223964
  - - 0.859768
    - 0.598571
    - 0.520855
    - 0.231064
    - 0.080631
    - 0.226184
    - 0.086015
    - 0.200833
    - 0.212185
    - 0.237033
