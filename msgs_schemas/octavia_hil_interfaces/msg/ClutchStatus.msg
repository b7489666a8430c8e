# Clutch node state. Published on /clutch/status.
std_msgs/Header header
string phase                         # OPEN, TO_TOUCH_POINT, SLIP_CONTROL, LOCK_UP, CLOSED, SHIFT_OPEN, SHIFT_CLOSE, ANTI_STALL, CREEP
float64 release_travel_setpoint_mm
float64 touch_point_estimate_mm      # adapted touch (kiss) point
float64 target_engine_speed_rad_s    # slip-control target during drive-away (0 when unused)
bool is_open                         # travel beyond the touch point: no torque (shift may proceed)
bool is_closed                       # locked up after engagement
float64 engagement_time_s            # duration of the last drive-away engagement
