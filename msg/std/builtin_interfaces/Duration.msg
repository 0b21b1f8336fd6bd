# A signed span of time: seconds and nanoseconds.

# Whole seconds; any int32 value.
int32 sec

# Nanoseconds added to sec, in [0, 1e9).
uint32 nanosec
