# Statistics over one publish window of the load on the sun or the carrier bearing: the force
# that the gear (or carrier) body exerts on its bearing, in the plane of the gears [N]. That is
# minus the model's bearing force on its member (model::BearingForce); magnitudes are the same.
# The vector is expressed in the frame_id of the header of the message that carries it (in
# BearingLoads: the gearbox's fixed frame, docs/ros.md "Frames"). Planet bearings, whose loads
# turn with the carrier, are PlanetBearingLoad.

# Mean of the force vector over the window [N], in the header's frame_id; z is always 0 (plane
# model).
geometry_msgs/Vector3 mean_force

# Mean of the force magnitude |F| over the window [N], >= 0.
float64 mean_magnitude

# Smallest force magnitude in the window [N], >= 0.
float64 min_magnitude

# Largest force magnitude in the window [N], >= 0.
float64 peak_magnitude

# Root mean square of the force magnitude over the window [N], >= 0.
float64 rms_magnitude
