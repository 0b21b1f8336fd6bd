sun_position_x: 25 um
ring_position_x: 10 um
planet_radial: [25 um, 0 um]
planet_tangential: [25 um, -10 um, 0 mm, 1 um]
sun_runout: 25 um
ring_runout: 0.01 mm
planet_runout: [5 um]
planet_thickness: [10 um]
sun_thickness: {thickness: 25 um, first_tooth: 0}
ring_thickness: {thickness: 5 um, first_tooth: 3, tooth_count: 7}
