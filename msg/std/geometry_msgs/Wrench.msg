# Force and torque in free space, in the frame of the message that carries it.

# Force [N].
Vector3 force

# Torque [N*m].
Vector3 torque
