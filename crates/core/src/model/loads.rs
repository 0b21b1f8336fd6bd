//! The external and inertial loads at one instant of a step: the sun torque, the inertial
//! loads of the nominal motion and the pin position errors' preload, with the pin angles the
//! contact search and the outputs of the same instant reuse.

use super::integrator::Integrator;
use super::state::NominalPose;
use super::{CARRIER, SUN, planet_dof};
use crate::geometry::GearSet;
use crate::manufacturing::ManufacturingErrors;

/// The loads of the latest solve's instant (after a step: of its end), sized once.
pub(super) struct Loads {
    /// External and inertial load on each degree of freedom [N, N·m].
    pub(super) force: Vec<f64>,
    /// Sine and cosine of each planet's pin angle.
    pub(super) pin_angles: Vec<(f64, f64)>,
    /// Each planet's pin position error in the global frame ([`pin_offset`]) [m].
    pub(super) pin_offsets: Vec<[f64; 2]>,
}

impl Loads {
    pub(super) fn new(n: usize, planets: usize) -> Loads {
        Loads {
            force: vec![0.0; n],
            pin_angles: vec![(0.0, 1.0); planets],
            pin_offsets: vec![[0.0; 2]; planets],
        }
    }

    /// The loads at `pose`.
    #[allow(clippy::needless_range_loop)]
    pub(super) fn at(
        &mut self,
        pose: &NominalPose,
        set: &GearSet,
        k: &Integrator,
        errors: &ManufacturingErrors,
    ) {
        self.force.iter_mut().for_each(|f| *f = 0.0);
        self.force[SUN + 2] = pose.sun_torque - k.mass[SUN + 2] * pose.sun_accel;
        let (mp, jp, kp) = (
            k.mass[planet_dof(0)],
            k.mass[planet_dof(0) + 2],
            k.bearing[2],
        );
        let (w, dw) = (pose.carrier_speed, pose.carrier_accel);
        for (i, planet) in set.planets.iter().enumerate() {
            let p = planet_dof(i);
            let phi = pose.carrier_angle + planet.angle;
            // The contact search of this instant (and the outputs after the last) use them too.
            let (s, c) = phi.sin_cos();
            self.pin_angles[i] = (s, c);
            let a = set.centre_distance;
            // Centrifugal and Euler loads of the nominal pin motion.
            self.force[p] += mp * (w * w * a * c + dw * a * s);
            self.force[p + 1] += mp * (w * w * a * s - dw * a * c);
            self.force[p + 2] = -jp * dw * (1.0 + pose.spin_ratio / pose.carrier_ratio);
            // Pin position error: the bearing's unstretched position moves with the carrier.
            let e = pin_offset(errors, i, (s, c));
            self.pin_offsets[i] = e;
            for d in 0..2 {
                self.force[p + d] += kp * e[d];
                self.force[CARRIER + d] -= kp * e[d];
            }
        }
    }
}

/// Displacement of planet `i`'s pin from its nominal position [m], global frame, for a pin at
/// angle `phi`: radial outward, tangential positive against the carrier's rotation, so that a
/// positive error makes the planet meet the sun's driving flanks first ("pushed ahead" in the
/// paper's words) and carry the highest load.
/// `(s, c)` = `phi.sin_cos()`.
fn pin_offset(errors: &ManufacturingErrors, i: usize, (s, c): (f64, f64)) -> [f64; 2] {
    let er = ManufacturingErrors::of(&errors.planet_radial, i);
    let et = ManufacturingErrors::of(&errors.planet_tangential, i);
    [er * c + et * s, er * s - et * c]
}
