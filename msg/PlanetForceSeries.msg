# The force on one planet bearing at every internal step of a window (in BearingLoadWaveform),
# as the components along its pin of PlanetBearingLoad [N]: radial (positive outward from the
# carrier axis) and tangential (positive in the direction of positive rotation).

# Radial component at each step [N]; as long as the waveform's time_offset.
float64[] radial

# Tangential component at each step [N]; as long as the waveform's time_offset.
float64[] tangential
