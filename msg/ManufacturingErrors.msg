# A complete set of manufacturing errors (topic manufacturing_errors): it replaces the set in
# force at the next internal step, and the node reports the set it applies back on its status.
# Field names are those of the model's error set (src/errors.rs) and of the errors file, so a
# diagnostic that names a field names it here too. Every length is in metres, of either sign,
# zero for an error-free gearbox; the node rejects a non-finite value or one whose magnitude
# exceeds 0.2 mm (errors::MAX_ERROR), and then keeps the set in force.
#
# Frames and signs (REP 103, docs/ros.md "Frames"): the gearbox's fixed frame (the frame_id of
# the outputs) is right-handed, its origin on the carrier axis, x and y in the plane of the
# gears and z along the axis, pointing so that the input (sun) rotation is positive about +z
# (counterclockwise seen from +z). Rotations are positive in that direction. A gear's own frame
# rotates with the gear about the same z; its x axis is the axis of its tooth 0. Teeth are
# numbered 0 .. Z-1 in the direction of positive rotation.
# Per-planet arrays hold at most one entry per planet, planet 1 first, in the order of the
# configured planet angles; missing entries are zero, and more entries than planets reject the
# message.

# stamp: when the set was issued (ROS time on the node's clock; it applies from the first step
# that ends after it). frame_id: not read (the errors are scalars in the frames above), may be
# empty.
std_msgs/Header header

# Displacement of the sun's axis along the fixed frame's x axis [m] (fixed in space, so it
# turns relative to the carrier).
float64 sun_position_x

# Displacement of the ring's axis along the fixed frame's x axis [m].
float64 ring_position_x

# Radial position error of each planet pin [m], positive away from the carrier axis.
float64[] planet_radial

# Tangential position error of each planet pin [m], positive for a pin moved against the
# direction of carrier rotation, so that its planet meets the sun's driving flanks before the
# others: the paper's "pushed ahead of the other planets", which then carries the highest load
# (a pin moved with the rotation unloads its planet). The model's convention (src/errors.rs).
float64[] planet_tangential

# Runout of the sun [m]: the offset of the centre of its teeth from its axis of rotation, along
# the sun's own x axis (so it rotates with the sun).
float64 sun_runout

# Runout of the ring [m], along the ring's own x axis.
float64 ring_runout

# Runout of each planet [m], along that planet's own x axis (rotates with the planet).
float64[] planet_runout

# Tooth thickness error of all teeth of each planet [m]: the increase of the circular tooth
# thickness at the reference circle (both flanks move outward by half of it).
float64[] planet_thickness

# Tooth thickness error on a contiguous run of sun teeth.
ToothRunError sun_thickness

# Tooth thickness error on a contiguous run of ring teeth.
ToothRunError ring_thickness
