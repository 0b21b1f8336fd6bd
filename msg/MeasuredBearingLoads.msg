# Measured bearing loads at one instant (topic measured/load_samples): one entry per bearing a
# sensor measured, any subset of sun, carrier and planets, each a vector or a magnitude
# (MeasuredBearingLoad). The twin averages the samples of each bearing over every predicted
# publish window and compares the result with the window (residuals), as it does with
# BearingLoads on measured/bearing_loads; bearings without samples are not compared.

# stamp: when the loads were measured (ROS time; simulated time under use_sim_time).
# frame_id: unused, may be empty (each entry's frame is given in MeasuredBearingLoad).
std_msgs/Header header

# The bearings measured, each at most once.
MeasuredBearingLoad[] loads
