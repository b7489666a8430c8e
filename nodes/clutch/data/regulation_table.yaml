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
      cost: 3.3291
      engagement_time_s: 2.8
      oscillation_p2p_nm: 19.8468
      peak_jerk_m_s3: 6.2179
      slip_energy_j: 41883.134
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 2.0
      cost: 3.7438
      engagement_time_s: 2.5
      oscillation_p2p_nm: 19.4963
      peak_jerk_m_s3: 8.6054
      slip_energy_j: 43111.1968
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 2.0
      cost: 4.2241
      engagement_time_s: 2.58
      oscillation_p2p_nm: 18.4883
      peak_jerk_m_s3: 9.2265
      slip_energy_j: 56797.4613
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 2.0
      cost: 5.1966
      engagement_time_s: 2.36
      oscillation_p2p_nm: 98.6651
      peak_jerk_m_s3: 10.0426
      slip_energy_j: 59736.2098
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 2.0
      cost: 9.6082
      engagement_time_s: 1.05
      oscillation_p2p_nm: 416.7436
      peak_jerk_m_s3: 23.2697
      slip_energy_j: 18871.3609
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
      cost: 3.3131
      engagement_time_s: 2.72
      oscillation_p2p_nm: 18.4642
      peak_jerk_m_s3: 6.0439
      slip_energy_j: 44147.5672
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 8.0
      cost: 3.6752
      engagement_time_s: 2.44
      oscillation_p2p_nm: 15.5624
      peak_jerk_m_s3: 8.0051
      slip_energy_j: 47462.1446
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 8.0
      cost: 4.182
      engagement_time_s: 2.44
      oscillation_p2p_nm: 18.818
      peak_jerk_m_s3: 9.1084
      slip_energy_j: 57604.0139
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 8.0
      cost: 5.4873
      engagement_time_s: 2.16
      oscillation_p2p_nm: 120.0783
      peak_jerk_m_s3: 10.6873
      slip_energy_j: 60041.4264
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 8.0
      cost: 6.9433
      engagement_time_s: 1.58
      oscillation_p2p_nm: 60.4946
      peak_jerk_m_s3: 25.7524
      slip_energy_j: 28554.601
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
    - 227.137711
    - 259.194474
    - 257.584659
    - 211.298728
    - 247.801796
  - - 257.698202
    - 85.380643
    - 182.66968
    - 182.003369
    - 217.074785
    - 231.072754
    - 238.475261
    - 255.381059
    - 142.860983
    - 252.62259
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
    - 0.806906
    - 1.290965
    - 0.459776
    - 0.338099
    - 0.143392
  - - 0.291332
    - 0.175418
    - 0.31601
    - 0.954245
    - 1.310445
    - 0.845369
    - 0.63568
    - 0.44204
    - 0.186792
    - 0.327297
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
    - 1.176556
    - 0.970083
    - 1.086896
    - 1.003619
    - 0.284608
  - - 1.662283
    - 0.55376
    - 1.005833
    - 1.045601
    - 1.190153
    - 1.199526
    - 1.061705
    - 1.053939
    - 0.988462
    - 0.243673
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
    - 23.657649
    - 33.200114
    - 46.57205
    - 99.358043
    - 13.343938
  - - 68.1071
    - 32.856188
    - 63.655351
    - 5.408671
    - 11.990488
    - 20.463901
    - 22.747155
    - 48.144552
    - 99.554939
    - 11.282011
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
    - 0.229383
    - 0.270736
    - 0.220261
    - 0.391348
    - 0.663602
  - - 0.859768
    - 0.598571
    - 0.520855
    - 0.231064
    - 0.080631
    - 0.293604
    - 0.232034
    - 0.218285
    - 0.546308
    - 0.349216
