# One named value of a diagnostic status.

# What the value is.
string key

# The value, as text.
string value
