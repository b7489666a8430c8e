# Design limits of the E-line shift map (nodes/shift/make_shift_map.py); validated by ShiftLimits.
# They sit inside the controller's guards of config/shift.yaml so the map never asks for a shift
# the state machine would refuse.
min_speed_after_upshift_rpm: 1287.5     # WLTP min drive speed n_idle + 0.125 (n_rated - n_idle), vehicle_params.md
max_speed_before_upshift_rpm: 4200.0    # rated 4000 rpm, cut-off 4400 rpm (ADVISOR FC_CI67_emis.m)
min_speed_before_downshift_rpm: 1100.0  # above the controller's forced-downshift lug limit (1050 rpm)
max_speed_after_downshift_rpm: 3800.0   # below the controller's 4000 rpm ceiling
kickdown_max_speed_rpm: 3800.0
hysteresis_fraction: 0.15               # downshift line 15 % below the upshift line ...
min_hysteresis_km_h: 3.0                # ... and at least 3 km/h below
