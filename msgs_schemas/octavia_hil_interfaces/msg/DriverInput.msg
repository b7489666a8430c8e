# Driver (or scenario) input to the plant. Published on /driver/input.
# header.stamp: the sim/wall time the input is meant for (in lockstep: the plant state stamp it answers).
std_msgs/Header header
float64 accelerator_pedal        # [0..1] accelerator pedal position, 1 = full load
float64 brake_pedal              # [0..1] brake pedal, 1 = maximum service brake torque
float64 steering_wheel_angle_rad # [rad] steering-wheel angle, positive = left
float64 road_grade_rad           # [rad] road grade the scenario imposes, positive = uphill
bool kickdown                    # accelerator pressed through the kickdown detent
