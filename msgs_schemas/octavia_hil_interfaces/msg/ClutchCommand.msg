# Clutch node -> plant clutch actuator. Published on /clutch/command.
std_msgs/Header header
float64 release_travel_setpoint_mm   # actuator setpoint, 0 = clutch closed (full clamp force)
bool engine_intervention             # drive-away launch control limits the engine torque ...
float64 accelerator_pedal_limit      # [0..1] ... then the engine sees min(driver pedal, limit)
