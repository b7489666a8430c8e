# One raw CAN frame as seen on the bus. Published on /can/rx for every frame the bridge receives.
std_msgs/Header header               # stamp = receive time on the ROS clock
builtin_interfaces/Time bus_timestamp  # interface (kernel) timestamp where available, else receive time
string channel                       # e.g. vcan0, ws://127.0.0.1:54701/
uint32 id                            # 11- or 29-bit identifier
bool is_extended_id
bool is_remote_frame
bool is_error_frame
uint8 dlc
uint8[<=8] data
