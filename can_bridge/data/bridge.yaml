# CAN bridge signal mapping (can_bridge.params.BridgeParams).
# r_dyn of the seed car, 195/65 R15 summer tyres: seed 000 (0.308 m).
dynamic_wheel_radius_m: 0.308
# Max torque announced in Motor_2 (10 Nm steps). >= 217 Nm, the peak of the ORNL-measured
# 1.9 TDI full-load curve (ADVISOR FC_CI67_emis.m), so Motor_1's 0..99.45 % covers the engine.
motor2_max_torque_nm: 220
# Motor_1 idle switch: pedal at or below this fraction.
idle_pedal_max: 0.02
# Motor_1 kickdown switch: PlantState has no kickdown flag, so pedal at or above this fraction.
kickdown_pedal_min: 0.99
# Motor_1 clutch switch: automated clutch released further than this [mm].
clutch_switch_travel_mm: 1.0
# Motor_2 brake light switch: brake pedal at or above this fraction.
brake_light_pedal_min: 0.02
