# The force on one bearing at every internal step of a window, in the frame of its BearingLoad
# (FRAME_GLOBAL for sun and carrier, FRAME_PLANET_PIN for planets) [N].

# x component at each step [N]; as long as the waveform's time_offset.
float64[] x

# y component at each step [N]; as long as the waveform's time_offset.
float64[] y
