# The status of one component of a system.

# Possible values of level.

byte OK=0
byte WARN=1
byte ERROR=2
byte STALE=3

# How bad it is: one of the values above.
byte level

# The component's name.
string name

# A human-readable description of the status.
string message

# The hardware the status refers to, if any.
string hardware_id

# Further named values about the status.
KeyValue[] values
