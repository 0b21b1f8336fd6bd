# One bearing's measured load at one instant (in MeasuredBearingLoads): what a load sensor gives,
# the force that the gear (or carrier) body exerts on its bearing in the plane of the gears (the
# sign of BearingLoad), either as a vector or only as its magnitude.
#
# Frames (docs/ros.md "Frames"): the sun's and the carrier's vector is `force`, in the header's
# frame_id, which must then be the gearbox's fixed frame (the twin's parameter frame_id); a
# planet's is given as scalar components along its pin, radial_force and tangential_force (as
# PlanetBearingLoad), which need no frame. The twin applies no transform: a sensor mounted
# otherwise must be rotated into these axes before it is published.

# Possible values of bearing.

# The sun bearing.
uint8 BEARING_SUN=0
# The carrier (output) bearing.
uint8 BEARING_CARRIER=1
# A planet bearing: which one is in planet.
uint8 BEARING_PLANET=2

# Possible values of quantity.

# The force is measured: force.x and force.y for the sun and the carrier, radial_force and
# tangential_force for a planet; magnitude is ignored (the twin takes the vector's length).
uint8 QUANTITY_VECTOR=0
# Only the magnitude is measured (e.g. a single load cell); force, radial_force and
# tangential_force are ignored.
uint8 QUANTITY_MAGNITUDE=1

# Which bearing: one of BEARING_*.
uint8 bearing

# The planet, 0-based (planet 1 is 0), in [0, N) when bearing is BEARING_PLANET; ignored
# otherwise.
uint32 planet

# What was measured: one of QUANTITY_*.
uint8 quantity

# Sun or carrier force vector [N] (QUANTITY_VECTOR), finite, in the header's frame_id; z is
# ignored (plane model). Must be 0 for a planet with QUANTITY_VECTOR (its components are below).
geometry_msgs/Vector3 force

# Planet force along the line from the carrier axis through its pin [N], positive outward
# (QUANTITY_VECTOR), finite. Must be 0 for the sun and the carrier with QUANTITY_VECTOR.
float64 radial_force

# Planet force perpendicular to radial_force in the plane of the gears [N], positive in the
# direction of positive rotation (QUANTITY_VECTOR), finite. Must be 0 for the sun and the
# carrier with QUANTITY_VECTOR.
float64 tangential_force

# Force magnitude [N], finite and >= 0 (QUANTITY_MAGNITUDE).
float64 magnitude
