# One manufacturing error as the live estimator sees it (in EstimatedErrors): its value with a
# standard deviation, or why it has none. The same verdicts as `gearbox-twin identify`
# (docs/identify.md).

# Possible values of verdict.

# The data demand it: value +- sigma (a runout: amplitude +- sigma, phase +- phase_sigma).
uint8 VERDICT_ESTIMATED=0
# Resolvable but not demanded: value +- sigma (its value were it fitted) is within 3 sigma of
# zero, or smaller than the resolution.
uint8 VERDICT_CONSISTENT_WITH_ZERO=1
# Its sigma (alone, or beside the estimated errors) exceeds the resolution: value and sigma are
# NaN; sigma_alone and sensitivity_per_micron are the evidence.
uint8 VERDICT_NOT_IDENTIFIABLE=2

# The error kind: the field of the errors file, e.g. planet_tangential, sun_runout.
string kind

# The planet, 0-based (planet 1 is 0); -1 for an error of the sun or the ring.
int32 planet

# The parameter's name, e.g. planet_tangential[1].
string name

# In words, e.g. "planet 2 tangential position error".
string description

# One of VERDICT_* above.
uint8 verdict

# Estimate [m] (a runout: its amplitude); NaN when not identifiable.
float64 value

# Standard deviation of value [m]; NaN when not identifiable.
float64 sigma

# A runout's phase from the gear's tooth-0 axis in the direction of rotation [rad] (angles
# integrated from the first operating point the estimator received); NaN for other errors, or
# when the amplitude is within 2 sigma of zero.
float64 phase

# Standard deviation of phase [rad]; NaN when phase is.
float64 phase_sigma

# Its standard deviation were it the only unknown [m].
float64 sigma_alone

# How many noise standard deviations 1 um of it moves the features (root sum of squares) [-].
float64 sensitivity_per_micron

# For an estimated error: the other errors that explain the data as well (swapping them in
# changes chi-square by less than the detection threshold), e.g. a planet's tooth thickness
# error for its tangential one (the same loads at twice the size); empty otherwise.
string[] alternatives

# The value each of alternatives would have in its place [m] (a runout: amplitude).
float64[] alternative_values

# Its tolerance (the identify.tolerances file) [m]; NaN when it has none.
float64 tolerance

# True when |value| - z sigma exceeds the tolerance (z: the file's confidence): outside with
# confidence; this raises the `<node>: identify` WARN on /diagnostics.
bool outside_tolerance
