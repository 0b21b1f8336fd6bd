# Measured minus predicted load of the sun or the carrier bearing over one window.

# Measured minus predicted mean force vector [N], in the header's frame_id (the gearbox's fixed
# frame).
geometry_msgs/Vector3 mean_force

# Measured minus predicted mean force magnitude [N].
float64 mean_magnitude

# Measured minus predicted peak force magnitude [N]; NaN when the measurement has no peak.
float64 peak_magnitude

# mean_magnitude divided by the residuals' reference_load [-].
float64 normalized_mean_magnitude

# True when |normalized_mean_magnitude| exceeds the residuals' threshold.
bool alarm
