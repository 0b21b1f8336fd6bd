# The stamp and coordinate frame of the data in a message.

# When the data was acquired or computed.
builtin_interfaces/Time stamp

# The coordinate frame the data refer to.
string frame_id
