# Statistics over one publish window of the load on one bearing: the force that the gear (or
# carrier) body exerts on its bearing, in the plane of the gears [N]. That is minus the model's
# bearing force on its member (model::BearingForce); magnitudes are the same.

# Possible values of frame.

# Components along the global x and y axes (fixed in space; see ManufacturingErrors).
uint8 FRAME_GLOBAL=0
# Components in the frame of the planet's pin, which rotates with the carrier: x radially
# outward from the carrier axis through the pin, y in the direction of positive rotation.
uint8 FRAME_PLANET_PIN=1

# The frame of mean_force: the node publishes FRAME_GLOBAL for the sun and carrier and
# FRAME_PLANET_PIN for planets (in which a steady planet load has a steady vector).
uint8 frame

# Mean of the force vector over the window [N]; z is always 0 (plane model).
geometry_msgs/Vector3 mean_force

# Mean of the force magnitude |F| over the window [N], >= 0.
float64 mean_magnitude

# Smallest force magnitude in the window [N], >= 0.
float64 min_magnitude

# Largest force magnitude in the window [N], >= 0.
float64 peak_magnitude

# Root mean square of the force magnitude over the window [N], >= 0.
float64 rms_magnitude
