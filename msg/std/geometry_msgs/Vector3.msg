# A vector in free space (a direction and magnitude, not a point).

float64 x
float64 y
float64 z
