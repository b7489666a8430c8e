# Drive-away regulation parameters, rows = pedal_rate_per_s, columns = pedal_level.
# Written by `python -m nodes.clutch.optimiser`; see meta for the cost and the run.
regulation_table:
  meta:
    cost: J = w_osc*p2p/100Nm + w_jerk*jerk/10m/s3 + w_slip*E/10kJ + w_time*t/1s +
      100*stall + 100*not_locked + 20*max(0, t - t_max)/1s (see nodes/clutch/metrics.py)
    weights:
      oscillation_per_100nm: 1.0
      jerk_per_10m_s3: 1.0
      slip_energy_per_10kj: 0.5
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
      cost: 2.1066
      engagement_time_s: 2.06
      oscillation_p2p_nm: 68.9284
      peak_jerk_m_s3: 5.7285
      slip_energy_j: 4529.6993
      stalled: false
    - pedal_level: 0.2
      pedal_rate_per_s: 0.5
      cost: 2.1947
      engagement_time_s: 2.03
      oscillation_p2p_nm: 83.3994
      peak_jerk_m_s3: 5.3526
      slip_energy_j: 4327.9076
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 0.5
      cost: 2.3529
      engagement_time_s: 2.28
      oscillation_p2p_nm: 92.5123
      peak_jerk_m_s3: 5.049
      slip_energy_j: 4776.6711
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 0.5
      cost: 1.9707
      engagement_time_s: 2.13
      oscillation_p2p_nm: 67.023
      peak_jerk_m_s3: 4.2192
      slip_energy_j: 4791.0032
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 0.5
      cost: 1.4939
      engagement_time_s: 2.23
      oscillation_p2p_nm: 22.7323
      peak_jerk_m_s3: 3.6901
      slip_energy_j: 4571.029
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 0.5
      cost: 1.4835
      engagement_time_s: 2.32
      oscillation_p2p_nm: 22.2004
      peak_jerk_m_s3: 3.2632
      slip_energy_j: 4783.6829
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 0.5
      cost: 1.4768
      engagement_time_s: 2.33
      oscillation_p2p_nm: 23.6321
      peak_jerk_m_s3: 2.7712
      slip_energy_j: 5288.1339
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 0.5
      cost: 1.6886
      engagement_time_s: 2.15
      oscillation_p2p_nm: 38.8201
      peak_jerk_m_s3: 3.9891
      slip_energy_j: 5129.0724
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 0.5
      cost: 1.6625
      engagement_time_s: 2.12
      oscillation_p2p_nm: 38.374
      peak_jerk_m_s3: 3.6607
      slip_energy_j: 5533.2324
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 0.5
      cost: 2.0033
      engagement_time_s: 2.1
      oscillation_p2p_nm: 57.3909
      peak_jerk_m_s3: 5.2605
      slip_energy_j: 5467.5326
      stalled: false
    - pedal_level: 0.1
      pedal_rate_per_s: 2.0
      cost: 2.0963
      engagement_time_s: 2.04
      oscillation_p2p_nm: 72.8996
      peak_jerk_m_s3: 5.3812
      slip_energy_j: 4344.7429
      stalled: false
    - pedal_level: 0.2
      pedal_rate_per_s: 2.0
      cost: 2.203
      engagement_time_s: 2.16
      oscillation_p2p_nm: 80.0374
      peak_jerk_m_s3: 5.3578
      slip_energy_j: 4375.9824
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 2.0
      cost: 2.5344
      engagement_time_s: 2.89
      oscillation_p2p_nm: 63.8988
      peak_jerk_m_s3: 5.1703
      slip_energy_j: 10228.1021
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 2.0
      cost: 2.4928
      engagement_time_s: 1.98
      oscillation_p2p_nm: 77.9433
      peak_jerk_m_s3: 8.8953
      slip_energy_j: 4597.2295
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 2.0
      cost: 2.4191
      engagement_time_s: 1.89
      oscillation_p2p_nm: 28.929
      peak_jerk_m_s3: 13.3112
      slip_energy_j: 4633.2007
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 2.0
      cost: 2.5165
      engagement_time_s: 2.06
      oscillation_p2p_nm: 36.3935
      peak_jerk_m_s3: 12.1616
      slip_energy_j: 6368.1343
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 2.0
      cost: 2.3303
      engagement_time_s: 1.63
      oscillation_p2p_nm: 38.9732
      peak_jerk_m_s3: 11.9193
      slip_energy_j: 5191.9041
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 2.0
      cost: 2.2316
      engagement_time_s: 1.53
      oscillation_p2p_nm: 29.5127
      peak_jerk_m_s3: 12.1075
      slip_energy_j: 5333.8327
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 2.0
      cost: 2.2682
      engagement_time_s: 1.35
      oscillation_p2p_nm: 41.9374
      peak_jerk_m_s3: 11.8631
      slip_energy_j: 5149.9153
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 2.0
      cost: 2.3796
      engagement_time_s: 1.27
      oscillation_p2p_nm: 50.0258
      peak_jerk_m_s3: 12.3117
      slip_energy_j: 5343.6106
      stalled: false
    - pedal_level: 0.1
      pedal_rate_per_s: 8.0
      cost: 2.0916
      engagement_time_s: 2.04
      oscillation_p2p_nm: 69.6659
      peak_jerk_m_s3: 5.6415
      slip_energy_j: 4375.424
      stalled: false
    - pedal_level: 0.2
      pedal_rate_per_s: 8.0
      cost: 2.2202
      engagement_time_s: 2.23
      oscillation_p2p_nm: 80.9115
      peak_jerk_m_s3: 5.2144
      slip_energy_j: 4413.6004
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 8.0
      cost: 2.4494
      engagement_time_s: 2.88
      oscillation_p2p_nm: 50.0733
      peak_jerk_m_s3: 5.0053
      slip_energy_j: 11683.6377
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 8.0
      cost: 2.6521
      engagement_time_s: 2.79
      oscillation_p2p_nm: 59.0955
      peak_jerk_m_s3: 7.6231
      slip_energy_j: 9237.0347
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 8.0
      cost: 2.685
      engagement_time_s: 2.48
      oscillation_p2p_nm: 35.3654
      peak_jerk_m_s3: 8.9085
      slip_energy_j: 13930.142
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 8.0
      cost: 3.2155
      engagement_time_s: 2.0
      oscillation_p2p_nm: 36.4422
      peak_jerk_m_s3: 16.3609
      slip_energy_j: 12299.4721
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 8.0
      cost: 3.4778
      engagement_time_s: 1.85
      oscillation_p2p_nm: 29.1581
      peak_jerk_m_s3: 17.8178
      slip_energy_j: 16989.423
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 8.0
      cost: 3.943
      engagement_time_s: 1.58
      oscillation_p2p_nm: 40.0009
      peak_jerk_m_s3: 23.4722
      slip_energy_j: 14436.5129
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 8.0
      cost: 4.3688
      engagement_time_s: 1.4
      oscillation_p2p_nm: 61.3312
      peak_jerk_m_s3: 24.152
      slip_energy_j: 18405.1852
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 8.0
      cost: 6.6684
      engagement_time_s: 2.82
      oscillation_p2p_nm: 35.641
      peak_jerk_m_s3: 15.6336
      slip_energy_j: 78052.8188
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
  - - 88.622851
    - 85.081977
    - 90.411439
    - 91.240031
    - 85.995725
    - 90.690051
    - 96.279036
    - 94.808644
    - 99.899571
    - 100.052937
  - - 85.595266
    - 85.761024
    - 93.184976
    - 86.243413
    - 85.575744
    - 113.581929
    - 99.568724
    - 99.568724
    - 98.782163
    - 104.969812
  - - 86.30761
    - 85.158962
    - 115.581839
    - 129.974941
    - 161.378988
    - 152.711007
    - 193.277338
    - 201.222227
    - 208.436303
    - 257.688421
  speed_rise_time_s:
  - - 0.13788
    - 0.574861
    - 0.150783
    - 0.082481
    - 1.073933
    - 0.403564
    - 0.35272
    - 0.790515
    - 0.552969
    - 0.843548
  - - 0.506064
    - 0.370277
    - 1.373029
    - 0.523513
    - 0.679323
    - 0.910979
    - 1.421325
    - 0.219616
    - 0.361775
    - 0.741445
  - - 0.423891
    - 0.440603
    - 0.852587
    - 0.457319
    - 0.319566
    - 0.284236
    - 0.386798
    - 0.78514
    - 0.41602
    - 0.791294
  torque_rise_time_s:
  - - 0.202546
    - 0.070393
    - 0.30447
    - 0.22748
    - 0.279462
    - 0.221187
    - 0.171689
    - 0.319515
    - 0.2107
    - 0.132566
  - - 0.144064
    - 0.183758
    - 0.959763
    - 0.161448
    - 0.137857
    - 0.056324
    - 0.06741
    - 0.06741
    - 0.068497
    - 0.051611
  - - 0.150644
    - 0.219036
    - 0.984561
    - 0.273364
    - 0.29659
    - 0.229952
    - 0.186968
    - 0.190385
    - 0.217367
    - 1.296596
  lock_slip_rad_s:
  - - 89.583843
    - 66.458454
    - 86.755715
    - 10.55345
    - 6.097456
    - 19.318837
    - 47.338409
    - 37.644475
    - 72.351439
    - 50.733612
  - - 29.725479
    - 30.027522
    - 6.18054
    - 79.095231
    - 5.589595
    - 8.933104
    - 5.914686
    - 67.508688
    - 82.793626
    - 62.36245
  - - 63.238635
    - 88.754941
    - 10.558468
    - 41.404354
    - 6.373374
    - 17.663421
    - 16.671462
    - 19.055041
    - 14.407296
    - 56.601476
  lock_time_constant_s:
  - - 0.217868
    - 0.460187
    - 0.354006
    - 0.208969
    - 0.272132
    - 0.286021
    - 0.317596
    - 0.279878
    - 0.300833
    - 0.27244
  - - 0.573512
    - 0.170446
    - 0.47304
    - 0.636378
    - 0.290624
    - 0.264804
    - 0.649956
    - 0.302152
    - 0.305107
    - 0.280215
  - - 0.554418
    - 0.281876
    - 0.54386
    - 0.244292
    - 0.455672
    - 0.257499
    - 0.232368
    - 0.239106
    - 0.372651
    - 0.234092
