# Which internal model steps a published window aggregates, and how trustworthy they are.
# Windows tile model time without gaps or overlap unless FLAG_SKIPPED_AHEAD says otherwise:
# a window covers [header.stamp, header.stamp + duration) of the message that carries it.

# Bits of flags.

# No valid operating point for longer than the input timeout: the model ran on the last one.
uint32 FLAG_STALE_INPUT=1
# The model fell behind real time and skipped steps before this window (model time jumped).
uint32 FLAG_SKIPPED_AHEAD=2
# At least one step of the window was quarantined (non-finite state or failed contact solve).
uint32 FLAG_QUARANTINED=4
# A new manufacturing error set took effect within this window.
uint32 FLAG_ERRORS_CHANGED=8
# The model is still settling after start-up or a reset (initial transient).
uint32 FLAG_SETTLING=16

# Length of the window in model time (step_count internal steps of step_size).
builtin_interfaces/Duration duration

# Index of the window's first internal step, counted from 0 at the model's start.
uint64 first_step

# Number of internal steps aggregated in the window, >= 1.
uint32 step_count

# The internal time step of the model (model time).
builtin_interfaces/Duration step_size

# Bitwise OR of the FLAG_* values above; 0 for a normal window.
uint32 flags
