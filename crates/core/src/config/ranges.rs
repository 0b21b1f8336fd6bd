//! The one valid range of each quantity that more than one input sets (the configuration,
//! the node's parameters, CLI flags), with the reason for each bound.

/// The bound on |input torque| [N·m] wherever a torque enters (this configuration, the node's
/// `operating_point` topic and `limits.max_input_torque` parameter, `simulate --profile`,
/// replayed bags): a finite torque in [−10 000, 10 000] N·m, of either sign (drive or coast).
/// Why 10 000 N·m: about 7× the OH-58's rated 1412 N·m, where the linear-elastic model's fillet
/// stresses (≈ 0.4 GPa at rated torque, linear in the load) pass 2.5 GPa, beyond the strength
/// of any gear steel: a larger value is a sensor fault, not a gearbox state. Symmetric, because
/// the involute flanks are mirror images: a braking torque loads the coast flanks as a driving
/// one loads the drive flanks.
pub const MAX_INPUT_TORQUE: f64 = 10_000.0;

/// The valid range of an input torque, as error messages state it.
pub fn input_torque_range() -> String {
    format!("a finite value in [-{MAX_INPUT_TORQUE}, {MAX_INPUT_TORQUE}] N*m")
}

/// Whether a torque [N·m] lies in the valid range ([`MAX_INPUT_TORQUE`]).
pub fn input_torque_is_valid(torque: f64) -> bool {
    torque.is_finite() && torque.abs() <= MAX_INPUT_TORQUE
}

/// The one valid range of each quantity that more than one input sets (this configuration, the
/// node's ROS parameters and params files, CLI flags), so that `config check`, `run`, `replay`
/// and the parameter services accept the same values (issue 20, item 6). Each bound's reason:
///
/// Fastest input (sun) speed [rad/s]: 10 000 rad/s ≈ 95 500 rpm, 59× the OH-58's 1620 rpm and
/// beyond the fastest turbine gear drives (~50 000 rpm); a larger value is not a gearbox state.
/// The node's `limits.max_input_speed` (default 1000 rad/s) tightens it, never widens it.
pub const MAX_INPUT_SPEED: f64 = 10_000.0;
/// Internal time step [s]: at most 1e-3 s (under 2 steps per mesh cycle at 1620 rpm: no
/// contact history at all), at least 1e-6 s (the finest step of the convergence sweep,
/// scripts/dt-sweep; below it a simulated second costs more than a million LCPs and the
/// Newmark coefficients 1/(β dt²) pass 4e12, losing the bearing stiffness to round-off).
pub const TIME_STEP_RANGE: (f64, f64) = (1.0e-6, 1.0e-3);
/// Rayleigh μ [1/s]: 0 to 1e5 (the paper's 479 × 200; at 1e5 every mode below 8 kHz is
/// over-damped, ζ = μ/2ω > 1, so a larger μ only freezes the model).
pub const MASS_COEFFICIENT_RANGE: (f64, f64) = (0.0, 1.0e5);
/// Rayleigh η [s]: 0 to 1e-3 (the paper's 1.2e-7 × 8300; at 1e-3 the mesh mode at 573 Hz is
/// over-damped, ζ = ηω/2 ≈ 1.8).
pub const STIFFNESS_COEFFICIENT_RANGE: (f64, f64) = (0.0, 1.0e-3);
/// HHT-α [-]: the scheme is unconditionally stable and second-order only in [−1/3, 0].
pub const HHT_ALPHA_RANGE: (f64, f64) = (-1.0 / 3.0, 0.0);
/// Largest gear diameter (outer, root, bore, ring minor) [m]: 20 m, beyond the largest girth
/// gears built (~14 m); the FE mesher's coordinates are in metres and need no more.
pub const MAX_GEAR_DIAMETER: f64 = 20.0;
/// Largest face width [m]: 2 m, beyond the widest girth gears (~1.5 m). The plane model's
/// stiffness scales with it, so 1e300 m made every load vanish.
pub const MAX_FACE_WIDTH: f64 = 2.0;
/// Largest operating module [m]: 0.1 m (100 mm), twice the coarsest gears cut (~50 mm).
pub const MAX_MODULE: f64 = 0.1;
/// Young's modulus [Pa]: 1e8 Pa (20× softer than any gear polymer, POM ~3 GPa) to 1.2e12 Pa
/// (diamond, the stiffest bulk solid).
pub const YOUNGS_MODULUS_RANGE: (f64, f64) = (1.0e8, 1.2e12);
/// Density [kg/m³]: 100 (9× lighter than any solid gear material) to 22 600 (osmium, the
/// densest element).
pub const DENSITY_RANGE: (f64, f64) = (100.0, 22_600.0);
/// Largest bearing stiffness, translational [N/m] and rotational [N·m/rad]: 1e14, 1e5× the
/// stiffest rolling bearings (~1e9 N/m) and above the "rigid" support that stands for a held
/// carrier in tests (1e5 × 87.6e6 = 8.8e12 N/m); beyond it K_eff's conditioning beside the
/// 87.6e6 N/m planet bearings (a ratio past 1e6) leaves too few digits for the bearing forces.
pub const MAX_BEARING_STIFFNESS: f64 = 1.0e14;
/// Largest carrier mass [kg] and polar moment of inertia [kg·m²]: 1e5, a carrier heavier
/// than 100 t belongs to no gearbox this model can describe (diameters ≤ 20 m).
pub const MAX_CARRIER_INERTIA: f64 = 1.0e5;

/// `lo ≤ v ≤ hi` and finite, for a range of the constants above.
pub fn in_range(v: f64, (lo, hi): (f64, f64)) -> bool {
    v.is_finite() && v >= lo && v <= hi
}
