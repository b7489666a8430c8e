# Shift controller -> plant gear actuator. Published on /shift/gear_command.
std_msgs/Header header
int8 target_gear                     # 0 = neutral, 1..5
float64 shift_force_n                # axial force on the shift sleeve while moving (synchronizer load)
