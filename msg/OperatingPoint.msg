# The measured operating point of the gearbox: the twin's main input (topic operating_point).
# The twin holds or interpolates it between messages; a NaN, infinite or out-of-range value
# rejects the whole message and the last valid operating point stays in force.

# stamp: when the speed and torque were measured: ROS time on the node's clock (system time, or
# /clock under use_sim_time; docs/ros.md "Time"); 0 means "when received".
# frame_id: not read (the message holds no vector), may be empty.
std_msgs/Header header

# Angular speed of the sun (input) shaft [rad/s], >= 0, positive in the direction of input
# rotation (the direction in which the planet angles of the configuration are counted).
# 1620 rpm is 169.65 rad/s.
float64 input_speed

# Torque applied to the sun (input) shaft [N*m], positive when it drives the gearbox in the
# direction of input rotation. The OH-58 rated torque is 1412 N*m.
float64 input_torque
