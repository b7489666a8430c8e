# Vehicle data decoded from CAN frames (engine ECU, ABS, steering). Published on /can/measured.
# Units as on the bus (VAG-COM shows these); NaN where the frame carrying it has not been seen yet.
std_msgs/Header header               # stamp = bus timestamp of the newest frame used
float64 engine_speed_rpm             # Motor_1
float64 accelerator_pedal_percent    # Motor_1
float64 engine_torque_nm             # Motor_1 inner torque [% of Motor_2 max torque] -> Nm
float64 wheel_speed_fl_km_h          # Bremse_3
float64 wheel_speed_fr_km_h
float64 wheel_speed_rl_km_h
float64 wheel_speed_rr_km_h
float64 vehicle_speed_km_h           # Bremse_1
float64 steering_angle_deg           # Lenkwinkel_1, positive = left
float64 lateral_accel_m_s2
float64 yaw_rate_deg_s               # Bremse_5
int8 gear                            # our gearbox frame (-1 unknown)
float64 clutch_release_travel_mm     # our gearbox frame
