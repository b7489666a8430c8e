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
      cost: 2.5593
      engagement_time_s: 2.08
      oscillation_p2p_nm: 80.6667
      peak_jerk_m_s3: 5.1022
      slip_energy_j: 4326.2707
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 0.5
      cost: 1.741
      engagement_time_s: 2.8
      oscillation_p2p_nm: 12.4417
      peak_jerk_m_s3: 3.2265
      slip_energy_j: 5249.8519
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 0.5
      cost: 1.8204
      engagement_time_s: 2.55
      oscillation_p2p_nm: 21.0346
      peak_jerk_m_s3: 3.5764
      slip_energy_j: 5189.713
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 0.5
      cost: 1.7236
      engagement_time_s: 2.36
      oscillation_p2p_nm: 24.5518
      peak_jerk_m_s3: 3.2265
      slip_energy_j: 4991.2848
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 0.5
      cost: 1.616
      engagement_time_s: 2.39
      oscillation_p2p_nm: 13.1233
      peak_jerk_m_s3: 3.2265
      slip_energy_j: 4899.9816
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 0.5
      cost: 1.6341
      engagement_time_s: 2.33
      oscillation_p2p_nm: 16.3943
      peak_jerk_m_s3: 3.2265
      slip_energy_j: 5033.7916
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 0.5
      cost: 1.7532
      engagement_time_s: 2.47
      oscillation_p2p_nm: 22.9931
      peak_jerk_m_s3: 3.2265
      slip_energy_j: 5479.2381
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 0.5
      cost: 1.7784
      engagement_time_s: 2.91
      oscillation_p2p_nm: 8.2998
      peak_jerk_m_s3: 3.2265
      slip_energy_j: 7084.0951
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 0.5
      cost: 1.753
      engagement_time_s: 2.8
      oscillation_p2p_nm: 10.0356
      peak_jerk_m_s3: 3.2265
      slip_energy_j: 6691.4019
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
      cost: 2.5654
      engagement_time_s: 2.09
      oscillation_p2p_nm: 80.3687
      peak_jerk_m_s3: 5.1365
      slip_energy_j: 4297.6449
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 2.0
      cost: 2.7065
      engagement_time_s: 2.3
      oscillation_p2p_nm: 94.1039
      peak_jerk_m_s3: 4.7691
      slip_energy_j: 4865.6431
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 2.0
      cost: 2.3125
      engagement_time_s: 2.45
      oscillation_p2p_nm: 67.0569
      peak_jerk_m_s3: 3.9164
      slip_energy_j: 4945.9794
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 2.0
      cost: 1.9421
      engagement_time_s: 2.84
      oscillation_p2p_nm: 17.1382
      peak_jerk_m_s3: 3.9164
      slip_energy_j: 5416.5499
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 2.0
      cost: 1.7742
      engagement_time_s: 2.23
      oscillation_p2p_nm: 19.8241
      peak_jerk_m_s3: 3.9164
      slip_energy_j: 4947.0081
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 2.0
      cost: 1.8063
      engagement_time_s: 2.24
      oscillation_p2p_nm: 23.0636
      peak_jerk_m_s3: 3.9164
      slip_energy_j: 4816.7101
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 2.0
      cost: 1.8255
      engagement_time_s: 2.11
      oscillation_p2p_nm: 28.4206
      peak_jerk_m_s3: 3.9164
      slip_energy_j: 5002.8326
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 2.0
      cost: 1.8821
      engagement_time_s: 2.03
      oscillation_p2p_nm: 35.7987
      peak_jerk_m_s3: 3.9164
      slip_energy_j: 5274.0851
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 2.0
      cost: 1.8546
      engagement_time_s: 2.16
      oscillation_p2p_nm: 30.1436
      peak_jerk_m_s3: 3.9164
      slip_energy_j: 4877.0345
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
      cost: 2.5564
      engagement_time_s: 2.13
      oscillation_p2p_nm: 81.9534
      peak_jerk_m_s3: 4.9508
      slip_energy_j: 4309.7494
      stalled: false
    - pedal_level: 0.3
      pedal_rate_per_s: 8.0
      cost: 2.7188
      engagement_time_s: 2.23
      oscillation_p2p_nm: 91.2449
      peak_jerk_m_s3: 5.1004
      slip_energy_j: 4691.437
      stalled: false
    - pedal_level: 0.4
      pedal_rate_per_s: 8.0
      cost: 2.3045
      engagement_time_s: 2.44
      oscillation_p2p_nm: 74.6658
      peak_jerk_m_s3: 3.5114
      slip_energy_j: 4943.7208
      stalled: false
    - pedal_level: 0.5
      pedal_rate_per_s: 8.0
      cost: 1.6671
      engagement_time_s: 2.76
      oscillation_p2p_nm: 24.2026
      peak_jerk_m_s3: 2.3126
      slip_energy_j: 5380.5421
      stalled: false
    - pedal_level: 0.6
      pedal_rate_per_s: 8.0
      cost: 1.5761
      engagement_time_s: 2.81
      oscillation_p2p_nm: 20.7228
      peak_jerk_m_s3: 1.9944
      slip_energy_j: 5081.1539
      stalled: false
    - pedal_level: 0.7
      pedal_rate_per_s: 8.0
      cost: 1.485
      engagement_time_s: 2.49
      oscillation_p2p_nm: 16.9629
      peak_jerk_m_s3: 2.2033
      slip_energy_j: 5110.1155
      stalled: false
    - pedal_level: 0.8
      pedal_rate_per_s: 8.0
      cost: 1.7264
      engagement_time_s: 2.16
      oscillation_p2p_nm: 41.0634
      peak_jerk_m_s3: 2.705
      slip_energy_j: 5069.1071
      stalled: false
    - pedal_level: 0.9
      pedal_rate_per_s: 8.0
      cost: 1.6349
      engagement_time_s: 2.8
      oscillation_p2p_nm: 10.1383
      peak_jerk_m_s3: 2.4185
      slip_energy_j: 8392.6138
      stalled: false
    - pedal_level: 1.0
      pedal_rate_per_s: 8.0
      cost: 1.6667
      engagement_time_s: 2.48
      oscillation_p2p_nm: 11.6014
      peak_jerk_m_s3: 2.9718
      slip_energy_j: 8493.0813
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
    - 85.140744
    - 97.355123
    - 96.212464
    - 89.17428
    - 86.769432
    - 92.365192
    - 112.560261
    - 147.630687
    - 140.706872
  - - 87.024277
    - 85.478242
    - 90.474518
    - 89.866578
    - 94.008794
    - 91.047101
    - 88.032418
    - 91.241583
    - 96.007422
    - 88.252335
  - - 257.698202
    - 85.556665
    - 87.85774
    - 88.658272
    - 93.194903
    - 85.612871
    - 91.039182
    - 91.42416
    - 117.551639
    - 130.172743
  speed_rise_time_s:
  - - 0.526333
    - 0.550559
    - 1.321335
    - 1.121561
    - 0.800621
    - 0.421444
    - 1.141475
    - 1.229351
    - 0.545105
    - 1.158488
  - - 0.322411
    - 0.251849
    - 0.276899
    - 0.56484
    - 0.946902
    - 1.324233
    - 0.824028
    - 1.054553
    - 0.942734
    - 0.778381
  - - 0.291332
    - 0.538973
    - 0.061263
    - 1.254806
    - 1.407873
    - 1.08054
    - 0.935396
    - 0.634916
    - 0.100943
    - 0.941843
  torque_rise_time_s:
  - - 0.128852
    - 0.143847
    - 1.121005
    - 1.019191
    - 1.976094
    - 2.072062
    - 1.839624
    - 2.389974
    - 1.762771
    - 1.445092
  - - 0.064827
    - 0.218137
    - 0.146545
    - 0.735527
    - 1.386751
    - 0.629846
    - 1.448174
    - 1.445206
    - 1.554366
    - 2.267753
  - - 1.662283
    - 0.198878
    - 0.574726
    - 0.466061
    - 0.970728
    - 2.419452
    - 1.903816
    - 1.693476
    - 2.281871
    - 1.851513
  lock_slip_rad_s:
  - - 39.972932
    - 64.960306
    - 55.313292
    - 36.665858
    - 6.047174
    - 34.723715
    - 16.005426
    - 26.290592
    - 45.698046
    - 83.562725
  - - 25.881216
    - 74.274985
    - 72.639924
    - 10.059624
    - 86.212281
    - 76.808033
    - 83.693006
    - 26.654408
    - 35.547457
    - 58.801344
  - - 68.1071
    - 56.144199
    - 16.927622
    - 9.261994
    - 33.562231
    - 90.414817
    - 17.412699
    - 19.420343
    - 86.75323
    - 57.055271
  lock_time_constant_s:
  - - 0.243602
    - 0.206942
    - 0.560497
    - 0.572891
    - 0.821953
    - 0.495385
    - 0.380513
    - 0.393595
    - 0.645565
    - 0.725825
  - - 0.261663
    - 0.206545
    - 0.31786
    - 0.21322
    - 0.169731
    - 0.285488
    - 0.491051
    - 0.437411
    - 0.35628
    - 0.493874
  - - 0.859768
    - 0.457155
    - 0.417029
    - 0.195013
    - 0.130463
    - 0.525885
    - 0.319099
    - 0.46332
    - 0.72296
    - 0.574604
