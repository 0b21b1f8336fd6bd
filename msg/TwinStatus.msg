# The state of the twin engine (topic status), once per publish window; the same figures also
# go to /diagnostics as diagnostic_msgs/DiagnosticArray.

# Possible values of state.

# Loading the configuration or computing the influence tables; no outputs yet.
uint8 STATE_STARTING=0
# Stepping in time, keeping up with its clock.
uint8 STATE_RUNNING=1
# No valid operating point within the input timeout; outputs are flagged FLAG_STALE_INPUT.
uint8 STATE_STALE=2
# Behind its clock and catching up within the configured bound.
uint8 STATE_CATCHING_UP=3
# Was too far behind and skipped model time; outputs are flagged FLAG_SKIPPED_AHEAD.
uint8 STATE_SKIPPED_AHEAD=4
# Stopped after a failure it cannot recover from; message says why.
uint8 STATE_FAULT=5

# stamp: when the status was taken: the node's clock (system time, or /clock under
# use_sim_time), the clock every stamp of the twin is on (docs/ros.md "Time").
# frame_id: the gearbox's fixed frame (parameter frame_id); the message holds no vector.
std_msgs/Header header

# One of STATE_* above.
uint8 state

# A human-readable reason for the state; empty when RUNNING.
string message

# Model time reached, as ROS time (the model time of the window stamps, docs/ros.md "Time").
builtin_interfaces/Time model_time

# Model seconds advanced per second of the pacing clock over the last window [-].
float64 real_time_factor

# How far model time is behind the node's clock (header.stamp - model_time), >= 0.
builtin_interfaces/Duration lag

# Age of the operating point in force on the node's clock (since it was received), >= 0; the
# largest Duration (sec 2147483647, nanosec 999999999) before any operating point.
builtin_interfaces/Duration input_age

# Internal steps taken since start.
uint64 step_count

# Internal steps skipped since start to catch up with the clock.
uint64 skipped_steps

# Steps quarantined since start (non-finite state or failed contact solve).
uint64 quarantined_steps

# Mean computing time of one internal step over the last window (the machine's monotonic
# clock, whatever the node's clock is); 0 in a replay's recorded status.
builtin_interfaces/Duration step_time_mean

# Largest computing time of one internal step over the last window (as step_time_mean).
builtin_interfaces/Duration step_time_max

# The manufacturing error set in force.
ManufacturingErrors errors
