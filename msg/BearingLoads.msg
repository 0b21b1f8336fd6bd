# Bearing loads of the whole gear set over one publish window (topic bearing_loads; the same type
# carries measured loads on measured/bearing_loads, where the fields a sensor cannot give are
# NaN and window.step_count is the number of samples averaged).
#
# Frames (docs/ros.md "Frames"): the only vectors, sun.mean_force and carrier.mean_force, are in
# header.frame_id, the gearbox's fixed frame; the planets' loads are scalar components along
# their pins (PlanetBearingLoad), which need no frame.

# stamp: the start of the window: ROS time of its first step's model time (docs/ros.md "Time").
# frame_id: the gearbox's fixed frame (parameter frame_id), the frame of the vectors below.
std_msgs/Header header

# Which steps the statistics cover, and their flags.
PublishWindow window

# Load on the sun bearing, in header.frame_id.
BearingLoad sun

# Load on the carrier (output) bearing, in header.frame_id.
BearingLoad carrier

# Load on each planet bearing, planet 1 first, one per planet.
PlanetBearingLoad[] planets

# Load sharing of each planet [-]: the window mean of LS_i = |F_i| / sum_j |F_j| (paper eq. 5)
# with F the planet bearing forces at each step; one per planet, they sum to 1.
# An equal share is 1/N.
float64[] load_sharing

# Largest value of LS_i of each planet within the window [-], one per planet.
float64[] load_sharing_peak

# Overload sharing [-]: the largest LS_i of any planet in the window divided by the equal share
# 1/N, i.e. N * max_i load_sharing_peak[i]; 1 when the planets share the load equally.
float64 overload_sharing
