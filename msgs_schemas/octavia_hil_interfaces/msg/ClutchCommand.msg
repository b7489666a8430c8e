# Clutch node -> plant clutch actuator. Published on /clutch/command.
std_msgs/Header header
float64 release_travel_setpoint_mm   # actuator setpoint, 0 = clutch closed (full clamp force)
