# Measuring blocks of the ABS/ESP unit, address 03 (KWP2000 service 0x21).
# 001 = the four wheel speeds (facts: confirmed); 005 = steering angle, lateral acceleration,
# yaw rate (facts: "005 on some ABS units", ~; the seed paper logged these as control values).
# Formula types from the facts' formula table; 0x51/0x52/0x55 match the resolutions of the
# Lenkwinkel_1 / Bremse_2 / Bremse_5 frames closely.
address: 0x03
part_number: "1C0907379HIL"      # ours, not a real part number
component: "ABS/ESP HIL"         # ours
groups:
  1:
    - {name: "Wheel speed FL", unit: "km/h", formula: 0x07, source: wheel_speed_fl_km_h}
    - {name: "Wheel speed FR", unit: "km/h", formula: 0x07, source: wheel_speed_fr_km_h}
    - {name: "Wheel speed RL", unit: "km/h", formula: 0x07, source: wheel_speed_rl_km_h}
    - {name: "Wheel speed RR", unit: "km/h", formula: 0x07, source: wheel_speed_rr_km_h}
  5:
    - {name: "Steering angle", unit: "deg", formula: 0x51, source: steering_angle_deg}
    - {name: "Lateral acceleration", unit: "m/s2", formula: 0x52, source: lateral_accel_m_s2}
    - {name: "Yaw rate", unit: "deg/s", formula: 0x55, source: yaw_rate_deg_s}
    - {name: "Vehicle speed", unit: "km/h", formula: 0x07, source: vehicle_speed_km_h}
