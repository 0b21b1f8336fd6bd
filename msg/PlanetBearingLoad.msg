# Statistics over one publish window of the load on one planet bearing: the force that the
# planet body exerts on its bearing (on the pin), in the plane of the gears [N], minus the
# model's bearing force on the planet (model::BearingForce).
#
# The force is given by two scalar components along the planet's pin, not as a vector in the
# header's frame: radial is along the line from the carrier axis through the pin centre,
# positive outward; tangential is perpendicular to it in the plane of the gears, positive in the
# direction of positive rotation (z x radial, z the gearbox's axis). These axes turn with the
# carrier, so a steady planet load has steady components (in the fixed frame its vector would
# turn with the carrier, once per carrier revolution, and its window mean would shrink).

# Mean of the radial component over the window [N] (positive outward from the carrier axis).
float64 mean_radial_force

# Mean of the tangential component over the window [N] (positive in the direction of positive
# rotation).
float64 mean_tangential_force

# Mean of the force magnitude |F| over the window [N], >= 0.
float64 mean_magnitude

# Smallest force magnitude in the window [N], >= 0.
float64 min_magnitude

# Largest force magnitude in the window [N], >= 0.
float64 peak_magnitude

# Root mean square of the force magnitude over the window [N], >= 0.
float64 rms_magnitude
