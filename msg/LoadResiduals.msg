# Measured minus predicted bearing loads (topic residuals): what a monitoring pipeline alarms on.
# A measured BearingLoads message is aligned with the predicted window whose span contains its
# stamp.

# stamp: start of the predicted window the measurement was aligned with (as in BearingLoads).
# frame_id: the gearbox's fixed frame (parameter frame_id), the frame of the sun's and the
# carrier's mean_force residuals.
std_msgs/Header header

# The predicted window compared with, and its flags.
PublishWindow window

# Stamp of the measured BearingLoads message compared with (ROS time, as header.stamp).
builtin_interfaces/Time measured_stamp

# Load that normalises every residual [N], > 0: the configured reference, by default the
# predicted mean planet bearing load of the window (the sun's own load is near zero, so it
# cannot normalise its residual).
float64 reference_load

# Alarm threshold on the normalised residuals [-], > 0.
float64 threshold

# Alarm threshold on the absolute load sharing residuals [-], > 0.
float64 load_sharing_threshold

# Residual of the sun bearing.
BearingResidual sun

# Residual of the carrier bearing.
BearingResidual carrier

# Residual of each planet bearing, planet 1 first, one per planet.
PlanetBearingResidual[] planets

# Measured minus predicted load sharing of each planet [-], one per planet.
float64[] load_sharing

# Measured minus predicted overload sharing [-].
float64 overload_sharing

# True when any alarm above is set, or |load_sharing[i]| exceeds load_sharing_threshold.
bool alarm
