# OH-58 Kiowa helicopter planetary gear set, three equally spaced planets (same gears).
# Source: the paper's Table 1 and §2 (shared/seeds); items marked "not in the paper" are ours.
# Every dimensional value carries its unit; the program works in SI.
# Frame: origin on the carrier axis; angles and rotations are positive in the direction of the
# input (sun) rotation, clockwise in the paper's Fig. 1 seen from the front.
name: OH-58 Kiowa planetary, 3 planets

gears:
  face_width: 25.4 mm
  sun:
    teeth: 27
    outer_diameter: 84.07 mm
    root_diameter: 70.55 mm
    bore_diameter: 57.15 mm
  planet:
    teeth: 35
    outer_diameter: 105.0 mm
    root_diameter: 91.54 mm
    bore_diameter: 73.66 mm
  ring:
    teeth: 99
    minor_diameter: 271.8 mm
    root_diameter: 284.1 mm
    outer_diameter: 304.8 mm     # the rim is held fixed at this circle (paper §2)

material:
  youngs_modulus: 207 GPa
  poissons_ratio: 0.3
  density: 7595 kg/m^3

meshes:
  sun_planet:
    operating_module: 2.868 mm      # Table 1: 2a/(Zs+Zp)
    operating_pressure_angle: 24.6 deg
    # Not in the paper: a zero-backlash mesh touches its back flanks as soon as the soft planet
    # bearings deflect, which no real gearbox does; 0.1 mm is a usual allowance for 9 DP.
    backlash: 0.1 mm
  ring_planet:
    operating_module: 2.778 mm      # Table 1: 2a/(Zr-Zp)
    operating_pressure_angle: 20.19 deg
    backlash: 0.1 mm

# Generating tools (not in the paper). The tool module follows from the common base pitch of the
# meshes and the tool pressure angle: 22.5 deg gives 9 diametral pitch (2.8222 mm), which makes the
# sun and ring reference diameters 3.000 in and 11.000 in. The addenda are chosen so that the
# generated root diameters match Table 1 (see README, "Gear geometry").
cutters:
  rack:
    pressure_angle: 22.5 deg
    addendum_coefficient: 1.382
    tip_radius_coefficient: 0.30
  ring_shaper:
    teeth: 27
    profile_shift: 0.0
    addendum_coefficient: 1.175
    tip_radius_coefficient: 0.25

layout:
  planet_angles: [0 deg, 120 deg, 240 deg]   # 126/3 = 42: equally spaced, in phase

bearings:
  sun:
    translational_stiffness: 87.6e6 N/m
    rotational_stiffness: 0 N*m/rad
  # Held in translation (paper §2: the carrier's axis is the origin of the fixed frame, its
  # rotation is constrained, and only the sun and the planets sit on bearings). Another gearbox
  # can put the carrier on a bearing of its own, with its mass:
  #   carrier: {translational_stiffness: 87.6e6 N/m, rotational_stiffness: 0 N*m/rad}
  # and a top-level `carrier: {mass: 3.0 kg, polar_moment_of_inertia: 0.02 kg*m^2}`.
  carrier: fixed
  planet:
    translational_stiffness: 87.6e6 N/m
    rotational_stiffness: 0 N*m/rad

damping:                      # Rayleigh C = mu M + eta K (paper eq. 2)
  mass_coefficient: 479 1/s
  stiffness_coefficient: 1.2e-7 s

operating_point:
  input_speed: 1620 rpm
  input_torque: 1412 N*m

solver:
  # 5e-5 s: planet loads and load sharing within 1% of the converged sweep, the sun force's mean
  # about +10% (docs/model.md, "What the time step gets right", from scripts/dt-sweep).
  time_step: 5e-5 s
  # HHT-alpha integration (not in the paper, which names Newmark), with the contact loads
  # implicit at the end of each step (docs/model.md). At dt = 1e-4 s the tooth contacts switch
  # faster than the step resolves: with alpha = -0.05 the model gains energy and diverges at
  # light load (10% torque); -0.15 is the least damping that stays bounded at every load we
  # tried, -0.2 keeps a margin (spectral radius 0.67 at high frequency).
  hht_alpha: -0.2

# Finite-element model of the gear bodies (not in the paper; see crates/core/src/fe). Element counts per
# tooth sector of the teeth near the loaded one; the other teeth get about half.
fe:
  plane: strain
  elements_across_tooth: 12
  elements_along_flank: 16
  elements_along_fillet: 8
  elements_on_root_land: 2
  elements_in_rim: 8
  refined_teeth: 3
  roll_samples: 21
  fillet_samples: 21
  contact_depth: 0.8 mm
