# The state of a set of joints (e.g. topic joint_states, as joint_state_publisher and
# ros2_control's joint_state_broadcaster publish it). Each array is either empty (not measured)
# or as long as name, entry i belonging to joint name[i].

# When the state was measured; frame_id unused.
std_msgs/Header header

# Joint names.
string[] name

# Joint positions [rad] (revolute) or [m] (prismatic).
float64[] position

# Joint velocities [rad/s] (revolute) or [m/s] (prismatic).
float64[] velocity

# Joint efforts: torque [N*m] (revolute) or force [N] (prismatic).
float64[] effort
