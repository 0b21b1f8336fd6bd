# A complete set of manufacturing errors (topic manufacturing_errors): it replaces the set in
# force at the next internal step, and the node reports the set it applies back on its status.
# Every value is in metres, any sign, zero for an error-free gearbox.
#
# Frames and signs: the global frame is fixed in space with its origin on the carrier axis;
# rotations are positive in the direction of input (sun) rotation. A gear's own frame rotates
# with the gear; its x axis is the gear's reference direction (through the middle of tooth 0).
# Per-planet arrays have exactly one entry per planet, planet 1 first, in the order of the
# configured planet angles; a message with another length is rejected.
# Teeth are numbered 0 .. Z-1 in the direction of positive rotation, starting at tooth 0.

# stamp: when the set was issued. frame_id: unused, may be empty.
std_msgs/Header header

# Position error of the sun's bearing centre along the global x axis [m] (fixed in space, so it
# rotates in the carrier frame).
float64 sun_position_error_x

# Position error of the ring's centre along the global x axis [m].
float64 ring_position_error_x

# Radial position error of each planet pin [m], positive away from the carrier axis.
float64[] planet_pin_radial_error

# Tangential position error of each planet pin [m], positive in the direction of carrier
# rotation: a positive value pushes that planet ahead of the others, so it carries more load.
float64[] planet_pin_tangential_error

# Runout (eccentricity) of the sun [m]: the offset of its tooth centre from its axis of
# rotation, along the sun's own x axis (rotates with the sun).
float64 sun_runout

# Runout of the ring [m] along the ring's own x axis (the ring is fixed, so the offset is too).
float64 ring_runout

# Runout of each planet [m] along that planet's own x axis (rotates with the planet).
float64[] planet_runout

# Tooth thickness error of all teeth of each planet [m]: an offset of both flanks of every
# tooth along their normals, positive for a thicker tooth (less backlash, earlier contact).
float64[] planet_tooth_thickness_error

# Tooth thickness error of the affected sun teeth [m], same sign as above.
float64 sun_tooth_thickness_error

# Index of the first sun tooth with the thickness error, in [0, Zs).
uint32 sun_thickness_error_first_tooth

# Number of consecutive sun teeth with the thickness error, from the first one upwards
# (wrapping past tooth Zs-1), in [0, Zs]; the paper's case is a quarter: round(Zs/4).
uint32 sun_thickness_error_tooth_count

# Tooth thickness error of the affected ring teeth [m], same sign as above.
float64 ring_tooth_thickness_error

# Index of the first ring tooth with the thickness error, in [0, Zr).
uint32 ring_thickness_error_first_tooth

# Number of consecutive ring teeth with the thickness error, in [0, Zr]; a quarter is
# round(Zr/4).
uint32 ring_thickness_error_tooth_count
