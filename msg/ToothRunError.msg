# A tooth thickness error on a contiguous run of teeth of the sun or the ring.

# Increase of the circular tooth thickness at the reference circle [m] of each affected tooth
# (both flanks move outward by half of it); negative for thinner teeth.
float64 thickness

# Index of the first affected tooth, in [0, Z) (numbering as in ManufacturingErrors).
uint32 first_tooth

# Number of affected teeth, from first_tooth upwards and wrapping past tooth Z-1, in [0, Z]; 0
# affects none. The paper's case is a quarter, round(Z/4): 7 of the 27 sun teeth, 25 of the 99
# ring teeth.
uint32 tooth_count
