# The force on the sun or the carrier bearing at every internal step of a window (in
# BearingLoadWaveform), in the header's frame_id (the gearbox's fixed frame) [N], with the sign
# of BearingLoad.

# x component at each step [N]; as long as the waveform's time_offset.
float64[] x

# y component at each step [N]; as long as the waveform's time_offset.
float64[] y
