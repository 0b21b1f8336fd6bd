# One bearing's measured load at one instant (in MeasuredBearingLoads): what a load sensor gives,
# the force that the gear (or carrier) body exerts on its bearing in the plane of the gears (the
# sign of BearingLoad), either as a vector or only as its magnitude.
#
# Frames (REP 103: right-handed, z = x cross y): for the sun and the carrier, the gearbox's
# global frame (fixed in space, origin on the carrier axis, z along the axis so that input
# rotation is positive about +z); for a planet, its pin frame, which rotates with the carrier:
# x radially outward from the carrier axis through the pin, y in the direction of positive
# rotation, z parallel to the global z. The twin applies no transform: a sensor mounted in
# another frame must be rotated into this one before it is published.

# Possible values of bearing.

# The sun bearing.
uint8 BEARING_SUN=0
# The carrier (output) bearing.
uint8 BEARING_CARRIER=1
# A planet bearing: which one is in planet.
uint8 BEARING_PLANET=2

# Possible values of quantity.

# force.x and force.y are measured; magnitude is ignored (the twin takes |(force.x, force.y)|).
uint8 QUANTITY_VECTOR=0
# Only the magnitude is measured (e.g. a single load cell); force is ignored.
uint8 QUANTITY_MAGNITUDE=1

# Which bearing: one of BEARING_*.
uint8 bearing

# The planet, 0-based (planet 1 is 0), in [0, N) when bearing is BEARING_PLANET; ignored
# otherwise.
uint32 planet

# What was measured: one of QUANTITY_*.
uint8 quantity

# Force vector [N] (QUANTITY_VECTOR), finite, in the bearing's frame above; z is ignored (plane
# model).
geometry_msgs/Vector3 force

# Force magnitude [N], finite and >= 0 (QUANTITY_MAGNITUDE).
float64 magnitude
