# Shift controller -> plant gear actuator. Published on /shift/gear_command.
std_msgs/Header header
int8 target_gear                     # 0 = neutral, 1..5
float64 shift_force_n                # axial force on the shift sleeve while moving (synchronizer load)
bool engine_intervention             # shift controller intervenes in the engine (torque cut / rev match) ...
float64 accelerator_pedal_limit      # [0..1] ... then the engine sees min(driver pedal, limit)
