# Manufacturing errors estimated while the node runs (topic estimated_errors, when the ROS
# parameter identify.enabled is true), from a rolling window of the measured bearing loads
# (measured/bearing_loads) and the operating points, with the model's sensitivities computed in
# the background at the window's operating point (docs/identify.md, "Live estimation").

# stamp: end of the last measured window used (ROS time, docs/ros.md "Time").
# frame_id: the gearbox's fixed frame (parameter frame_id), in which the errors are defined
# (ManufacturingErrors); the message holds no vector.
std_msgs/Header header

# Start of the first measured window used (its stamp; ROS time, as header.stamp).
builtin_interfaces/Time window_start

# End of the last measured window used (its stamp plus its duration; ROS time).
builtin_interfaces/Time window_end

# Measured windows used (at most one per publish window of the measurement).
uint32 windows

# Features fitted: channels times features per channel.
uint32 features

# Operating point at which the sensitivities were computed: input speed [rad/s].
float64 sensitivity_speed

# Operating point at which the sensitivities were computed: input torque [N*m].
float64 sensitivity_torque

# Mean input speed of the operating points in the window [rad/s].
float64 window_speed

# Mean input torque of the operating points in the window [N*m].
float64 window_torque

# Chi-square of the whitened features without errors [-].
float64 chi2_nominal

# Chi-square of the whitened features after the fit [-].
float64 chi2

# Estimated input torque scale error (a nuisance, always fitted) [-].
float64 torque_scale

# Standard deviation of torque_scale [-].
float64 torque_scale_sigma

# Measured windows the estimator's bounded queue has dropped since the node started (the twin
# loop never waits for the estimator).
uint64 dropped_windows

# Every error of the model, in the order of the errors file.
ErrorEstimate[] errors
