planet_tangential:
  - 25 um
  - 0.025 mm
sun_thickness:
  thickness: 1e-5 m
