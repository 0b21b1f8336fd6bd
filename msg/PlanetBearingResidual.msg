# Measured minus predicted load of one planet bearing over one window, its force as the
# components along the pin of PlanetBearingLoad.

# Measured minus predicted mean radial component [N] (positive outward from the carrier axis).
float64 mean_radial_force

# Measured minus predicted mean tangential component [N] (positive in the direction of positive
# rotation).
float64 mean_tangential_force

# Measured minus predicted mean force magnitude [N].
float64 mean_magnitude

# Measured minus predicted peak force magnitude [N]; NaN when the measurement has no peak.
float64 peak_magnitude

# mean_magnitude divided by the residuals' reference_load [-].
float64 normalized_mean_magnitude

# True when |normalized_mean_magnitude| exceeds the residuals' threshold.
bool alarm
