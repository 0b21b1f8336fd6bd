# A wrench with a stamp and the frame it is expressed in.

# When it was measured; frame_id: the frame of wrench.
std_msgs/Header header

# The force and torque.
Wrench wrench
