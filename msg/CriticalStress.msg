# Critical tooth root stresses of every gear over one publish window (topic critical_stress).

# stamp: the start of the window: ROS time of its first step's model time (docs/ros.md "Time").
# frame_id: the gearbox's fixed frame (parameter frame_id); the message holds no vector.
std_msgs/Header header

# Which steps the extremes cover, and their flags.
PublishWindow window

# Sun gear (the headline stress, as in the paper).
GearStress sun

# Ring gear.
GearStress ring

# Each planet, planet 1 first, one per planet.
GearStress[] planets
