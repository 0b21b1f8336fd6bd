# Every internal step of one publish window, batched (topic bearing_load_waveform): the full-rate
# bearing forces for recording and offline validation.

# stamp: model time of the start of the window (the first step), mapped onto ROS time.
# frame_id: name of the gearbox's global frame.
std_msgs/Header header

# Which steps the waveform holds, and their flags.
PublishWindow window

# Model time of each step from header.stamp [s], ascending, one per step (window.step_count).
float64[] time_offset

# Force on the sun bearing at each step.
BearingForceSeries sun

# Force on the carrier bearing at each step.
BearingForceSeries carrier

# Force on each planet bearing at each step, planet 1 first, one series per planet.
BearingForceSeries[] planets
