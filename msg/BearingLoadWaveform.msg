# Every internal step of one publish window, batched (topic bearing_load_waveform): the full-rate
# bearing forces for recording and offline validation.

# stamp: the start of the window: ROS time of its first step's model time (docs/ros.md "Time").
# frame_id: the gearbox's fixed frame (parameter frame_id), the frame of sun and carrier.
std_msgs/Header header

# Which steps the waveform holds, and their flags.
PublishWindow window

# Model time of each step after header.stamp, ascending, one per step (window.step_count).
builtin_interfaces/Duration[] time_offset

# Force on the sun bearing at each step, in header.frame_id.
BearingForceSeries sun

# Force on the carrier bearing at each step, in header.frame_id.
BearingForceSeries carrier

# Force on each planet bearing at each step, planet 1 first, one series per planet: components
# along the pin.
PlanetForceSeries[] planets
