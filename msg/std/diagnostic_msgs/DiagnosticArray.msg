# The diagnostic status of some components of a system, published on /diagnostics.

# When the statuses were collected.
std_msgs/Header header

# One status per component.
DiagnosticStatus[] status
