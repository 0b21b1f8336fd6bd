# Critical tooth root stresses of every gear over one publish window (topic critical_stress).

# stamp: model time of the start of the window, mapped onto ROS time.
# frame_id: name of the gearbox's global frame.
std_msgs/Header header

# Which steps the extremes cover, and their flags.
PublishWindow window

# Sun gear (the headline stress, as in the paper).
GearStress sun

# Ring gear.
GearStress ring

# Each planet, planet 1 first, one per planet.
GearStress[] planets
