# Shift controller state. Published on /shift/status.
std_msgs/Header header
string state                         # e.g. DRIVING, UPSHIFT, DOWNSHIFT, DRIVE_AWAY, STOPPING, NEUTRAL, FAULT
string phase                         # e.g. CLUTCH_OPEN, TO_NEUTRAL, SELECT_SYNC, ENGAGED, CLUTCH_CLOSE, NONE
float64 time_in_phase_s
int8 current_gear                    # gear the controller believes engaged (0 = neutral)
int8 target_gear                     # gear being shifted to
string strategy                      # eline | fuzzy
uint32 shift_count
bool request_clutch_open             # controller asks the clutch node to open
bool allow_clutch_close              # the dog is engaged: the clutch may close (torque-matched)
string fault                         # empty, or what went wrong (timeout, blocked synchronizer ...)
