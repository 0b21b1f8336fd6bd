# Measured bearing loads at one instant (topic measured/load_samples): one entry per bearing a
# sensor measured, any subset of sun, carrier and planets, each a vector or a magnitude
# (MeasuredBearingLoad). The twin averages the samples of each bearing over every predicted
# publish window and compares the result with the window (residuals), as it does with
# BearingLoads on measured/bearing_loads; bearings without samples are not compared.

# stamp: when the loads were measured: ROS time on the node's clock (system time, or /clock
# under use_sim_time; docs/ros.md "Time"); 0 means "when received".
# frame_id: the frame of every `force` of loads: the gearbox's fixed frame (the twin's parameter
# frame_id); another is refused when a sun or carrier entry gives a vector, and it is not read
# otherwise (planet components and magnitudes need no frame).
std_msgs/Header header

# The bearings measured, each at most once.
MeasuredBearingLoad[] loads
