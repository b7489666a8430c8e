# Speed-tracking driver (nodes/driver/speed_driver.py). Force-domain PI + feed-forward with preview.
kp_n_per_m_s: 1500.0          # proportional gain on the speed error
ki_n_per_m: 300.0             # integral gain
preview_s: 1.0                # feed-forward looks this far ahead on the trace (human preview ~1 s)
feedback_preview_s: 0.3       # the error is taken against the reference this far ahead (actuation lag)
mass_kg: 1545.0               # 1.03 x 1500 kg (SAE J2263 rotating-mass allowance, vehicle_params.md)
road_load_f0_n: 235.79        # seed 000 eq. (2), read with v in m/s (vehicle_params.md)
road_load_f1_n_s_m: 1.3796
road_load_f2_n_s2_m2: 0.4428
full_pedal_force_n: 3500.0    # tractive force the driver expects at full pedal (between 1st and 5th)
full_brake_force_n: 12000.0   # braking force at brake pedal 1 (~0.8 g for 1.5 t)
coast_band_n: 150.0           # |force demand| below this: neither pedal (no pedal chatter)
standstill_speed_m_s: 0.3
standstill_brake: 0.3         # brake held while the trace stands still
