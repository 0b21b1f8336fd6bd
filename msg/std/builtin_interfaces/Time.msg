# A point in ROS time: seconds and nanoseconds since the epoch of the clock in use.

# Whole seconds; any int32 value.
int32 sec

# Nanoseconds added to sec, in [0, 1e9). Negative times keep this part positive:
# -1.7 s is {sec: -2, nanosec: 300000000}.
uint32 nanosec
