//! The contact search: at the predicted state of a solve, every tooth pair of every mesh
//! whose flanks can touch (`contact::mesh_pairs`), with the manufacturing errors' offsets,
//! runouts and tooth thicknesses, as the LCP's candidate unknowns: one per pair (real-time
//! tier) or one per pressure strip across its contact band (reference tier).

use super::state::NominalPose;
use super::{Errors, Params, SUN, planet_dof};
use crate::contact::{Flanks, MeshPose, PairSeparation, Side, mesh_pairs};
use crate::fe::halfplane;
use crate::fe::tables::{Flank, FlankPoint, GearId, LoadSpread, TablePoint, Tables};
use crate::manufacturing::ManufacturingErrors;
use std::f64::consts::PI;

/// Most candidate tooth pairs (both flanks) of one mesh the search keeps. A mesh of contact
/// ratio ε has at most ⌈ε⌉ + 1 pairs on each flank's roll range; 16 leaves room for
/// ε ≈ 7 on both flanks, far beyond any spur mesh.
const MAX_PAIRS_PER_MESH: usize = 16;
/// Most contact unknowns per planet (its two meshes, both flanks, each reference-tier strip
/// counted): 12 holds ε ≤ 2 on both flanks of both meshes with margin (the OH-58's meshes have
/// ε ≈ 1.5–1.9, backlash keeps the coast flanks mostly open).
pub(super) const MAX_PAIRS_PER_PLANET: usize = 12;

/// One unknown of the contact problem: a tooth pair (real-time tier) or one pressure strip of
/// a tooth pair (reference tier). `sep` is the pair's, with the gap and roll lengths of the
/// strip; `sep.point` stays the pair's point on the line of action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ContactPair {
    pub(super) planet: usize,
    pub(super) ring: bool,
    pub(super) sep: PairSeparation,
    /// How its load spreads over the flanks (the near field): a strip of the reference
    /// tier, or (real-time tier) a Hertz strip at the load the pair carried last step.
    pub(super) spread: LoadSpread,
    /// Real-time tier: the load [N] the Hertz near field is linearised about (see
    /// `Params::with_spread`); 0 for the reference tier's strips.
    pub(super) load_guess: f64,
    /// Index of the strip across its band (0 in the real-time tier).
    pub(super) point: u8,
    /// The strip's offset along the common tangent [m] (0 in the real-time tier).
    pub(super) offset: f64,
}

impl ContactPair {
    pub(super) fn flanks(&self) -> (Flank, Flank) {
        // Drive: sun and planet upper flanks; ring upper with planet lower (contact::separation).
        match (self.ring, self.sep.side) {
            (false, Side::Drive) => (Flank::Positive, Flank::Positive),
            (false, Side::Coast) => (Flank::Negative, Flank::Negative),
            (true, Side::Drive) => (Flank::Positive, Flank::Negative),
            (true, Side::Coast) => (Flank::Negative, Flank::Positive),
        }
    }
    pub(super) fn a_gear(&self) -> GearId {
        if self.ring { GearId::Ring } else { GearId::Sun }
    }

    /// Its flank points on gear A (sun or ring) and on the planet, located in their FE tables
    /// (every compliance read uses them; [`Params::pair_compliance`]).
    pub(super) fn locate(&self, tables: &Tables) -> [TablePoint; 2] {
        let (fa, fb) = self.flanks();
        [
            tables.locate(
                self.a_gear(),
                FlankPoint {
                    flank: fa,
                    roll: self.sep.a_roll,
                },
            ),
            tables.locate(
                GearId::Planet,
                FlankPoint {
                    flank: fb,
                    roll: self.sep.b_roll,
                },
            ),
        ]
    }

    /// The degrees of freedom the pair's gap depends on and its gradient with respect to them
    /// (G is sparse: six entries for a sun pair, three for a ring pair).
    pub(super) fn dofs(&self) -> ([usize; 6], [f64; 6], usize) {
        let p = planet_dof(self.planet);
        let gr = &self.sep.gradient;
        if self.ring {
            (
                [p, p + 1, p + 2, 0, 0, 0],
                [gr[3], gr[4], gr[5], 0.0, 0.0, 0.0],
                3,
            )
        } else {
            ([SUN, SUN + 1, SUN + 2, p, p + 1, p + 2], *gr, 6)
        }
    }

    /// What identifies a contact point from one step to the next: planet, mesh, side, the
    /// tooth of A and the strip, packed into one word (compared for every candidate against
    /// every pair loaded last step).
    pub(super) fn key(&self) -> PairKey {
        debug_assert!(self.planet < 1 << 16 && self.sep.a_tooth < 1 << 38);
        (self.planet as u64) << 48
            | u64::from(self.ring) << 47
            | u64::from(self.sep.side == Side::Coast) << 46
            | (self.sep.a_tooth as u64) << 8
            | u64::from(self.point)
    }

    /// Whether two contact points belong to the same tooth pair.
    pub(super) fn same_pair(&self, other: &ContactPair) -> bool {
        self.planet == other.planet
            && self.ring == other.ring
            && self.sep.side == other.sep.side
            && self.sep.a_tooth == other.sep.a_tooth
            && self.sep.b_tooth == other.sep.b_tooth
    }

    /// Whether the point is one strip of several (reference tier).
    pub(super) fn is_strip(&self) -> bool {
        matches!(self.spread, LoadSpread::Strip { .. })
    }
}

pub(super) type PairKey = u64;

/// The search's scratch, sized once.
pub(super) struct Search {
    /// Every candidate pair of the solve.
    pub(super) pairs: Vec<ContactPair>,
    separations: Vec<PairSeparation>,
}

impl Search {
    /// For `capacity` candidates at most ([`Params::max_unknowns`]).
    pub(super) fn new(capacity: usize) -> Search {
        Search {
            pairs: Vec::with_capacity(capacity),
            separations: Vec::with_capacity(MAX_PAIRS_PER_MESH),
        }
    }

    /// The candidates at `pose` about the predicted state `q_pred` into `pairs`, with the
    /// pin angles of the instant (`Loads::pin_angles`); false if one was left out (the
    /// model's maximum of unknowns reached, or a mesh without a common tangent).
    pub(super) fn run(
        &mut self,
        p: &Params,
        errors: &Errors,
        pose: &NominalPose,
        q_pred: &[f64],
        pin_angles: &[(f64, f64)],
    ) -> bool {
        let set = &p.set;
        let zr = set.ring.teeth as f64;
        // Contact search at the predicted state.
        self.pairs.clear();
        let e = &errors.given;
        let sun_phi = pose.sun_angle + q_pred[SUN + 2];
        let sun_centre = [
            q_pred[SUN] + e.sun_position_x + e.sun_runout * sun_phi.cos(),
            q_pred[SUN + 1] + e.sun_runout * sun_phi.sin(),
        ];
        let ring_phi = set.ring_space_axis_angle + PI / zr;
        let (ring_sin, ring_cos) = p.ring_sin_cos;
        let ring_centre = [
            e.ring_position_x + e.ring_runout * ring_cos,
            e.ring_runout * ring_sin,
        ];
        let mut complete = true;
        let carrier_angle = pose.carrier_angle;
        // Runout: the centre of the teeth turns with the gear (see below).
        let (sun_sin, sun_cos) = sun_phi.sin_cos();
        let sun_turn = [-e.sun_runout * sun_sin, e.sun_runout * sun_cos];
        let ring_turn = [-e.ring_runout * ring_sin, e.ring_runout * ring_cos];
        for (i, planet) in set.planets.iter().enumerate() {
            let pd = planet_dof(i);
            // `Loads::at` worked out the pin angle's sine and cosine at this instant.
            let (phi_sin, phi_cos) = pin_angles[i];
            debug_assert_eq!((phi_sin, phi_cos), (carrier_angle + planet.angle).sin_cos());
            let b_angle =
                carrier_angle + planet.tooth_axis_angle + pose.planet_spin + q_pred[pd + 2];
            let ro = ManufacturingErrors::of(&e.planet_runout, i);
            let (b_sin, b_cos) = b_angle.sin_cos();
            let b_centre = [
                set.centre_distance * phi_cos + q_pred[pd] + ro * b_cos,
                set.centre_distance * phi_sin + q_pred[pd + 1] + ro * b_sin,
            ];
            let b_turn = [-ro * b_sin, ro * b_cos];
            for ring in [false, true] {
                let (a_flanks, a_centre, a_angle, a_thick) = if ring {
                    (
                        &p.ring_flanks,
                        ring_centre,
                        ring_phi,
                        &errors.ring_thickness,
                    )
                } else {
                    (&p.sun_flanks, sun_centre, sun_phi, &errors.sun_thickness)
                };
                let pose = MeshPose {
                    a_centre,
                    a_angle,
                    b_centre,
                    b_angle,
                };
                self.separations.clear();
                complete &= mesh_pairs(
                    a_flanks,
                    &p.planet_flanks,
                    &pose,
                    a_thick,
                    &errors.planet_thickness[i],
                    &mut self.separations,
                    MAX_PAIRS_PER_MESH,
                );
                // Runout: the centre of the teeth turns with the gear.
                let a_turn = if ring { ring_turn } else { sun_turn };
                for sep in &self.separations {
                    let mut sep = *sep;
                    sep.gradient[2] += sep.gradient[0] * a_turn[0] + sep.gradient[1] * a_turn[1];
                    sep.gradient[5] += sep.gradient[3] * b_turn[0] + sep.gradient[4] * b_turn[1];
                    let pair = ContactPair {
                        planet: i,
                        ring,
                        sep,
                        // Set when the pair enters the LCP (it needs last step's load).
                        spread: LoadSpread::Hertz { half_width: 0.0 },
                        load_guess: 0.0,
                        point: 0,
                        offset: 0.0,
                    };
                    let band = p.band.map(|(strips, band)| {
                        let hertz = hertz_half_width(&pair, p.nominal_line_load, p.contact_modulus);
                        (strips, band * hertz)
                    });
                    complete &= push_contact_points(
                        &mut self.pairs,
                        p.max_unknowns,
                        pair,
                        band,
                        a_flanks,
                        &p.planet_flanks,
                    );
                }
            }
        }
        complete
    }
}

/// Appends the contact points of one tooth pair to `out`, until it holds `max` (false if some
/// did not fit): the pair itself, or (`band` = Some((strips, half-band [m]))) its strips,
/// those whose roll positions stay on both active flanks.
fn push_contact_points(
    out: &mut Vec<ContactPair>,
    max: usize,
    pair: ContactPair,
    band: Option<(usize, f64)>,
    a: &Flanks,
    b: &Flanks,
) -> bool {
    let Some((strips, half)) = band else {
        if out.len() >= max {
            return false;
        }
        out.push(pair);
        return true;
    };
    let internal = pair.ring;
    let width = 2.0 * half / strips as f64;
    let (la, lb) = (pair.sep.a_roll, pair.sep.b_roll);
    // Sag of a circle of radius r at offset s from its apex.
    let sag = |r: f64, s: f64| r - (r * r - s * s).max(0.0).sqrt();
    let on = |l: f64, range: (f64, f64)| l >= range.0 && l <= range.1;
    for j in 0..strips {
        // Offset along the common tangent, positive toward A's larger radii. An involute's arc
        // from its base is L²/(2 r_b), so the strip's roll is √(L² ± 2 r_b s); the planet's
        // roll falls on an external mesh and rises on the internal one.
        let s = -half + (j as f64 + 0.5) * width;
        let b_sign = if internal { 1.0 } else { -1.0 };
        let la2 = la * la + 2.0 * a.base_radius * s;
        let lb2 = lb * lb + b_sign * 2.0 * b.base_radius * s;
        if la2 <= 0.0 || lb2 <= 0.0 || s.abs() >= la.min(lb) {
            continue;
        }
        let (a_roll, b_roll) = (la2.sqrt(), lb2.sqrt());
        if !on(a_roll, a.roll_range) || !on(b_roll, b.roll_range) {
            continue;
        }
        // Rigid gap: the flanks' osculating circles (radii L_A, L_B) part as the sum of their
        // sags (external), or the planet's sag less the concave ring's (internal).
        let separation = if internal {
            sag(lb, s) - sag(la, s)
        } else {
            sag(la, s) + sag(lb, s)
        };
        if out.len() >= max {
            return false;
        }
        let mut sep = pair.sep;
        sep.gap += separation;
        sep.a_roll = a_roll;
        sep.b_roll = b_roll;
        out.push(ContactPair {
            sep,
            spread: LoadSpread::Strip { width },
            load_guess: 0.0,
            point: j as u8,
            offset: s,
            ..pair
        });
    }
    true
}

/// Hertz half-width [m] of a pair's contact at the load it is likely to carry: the mesh's
/// nominal line load `line_load` [N/m] (the near-field term depends on it only
/// logarithmically; the reference tier sizes its band with it).
pub(super) fn hertz_half_width(pair: &ContactPair, line_load: f64, contact_modulus: f64) -> f64 {
    let (la, lb) = (pair.sep.a_roll.max(1e-4), pair.sep.b_roll.max(1e-4));
    let inv_r = if pair.ring {
        1.0 / lb - 1.0 / la
    } else {
        1.0 / la + 1.0 / lb
    };
    halfplane::hertz_half_width(line_load, 1.0 / inv_r.max(1e-9), contact_modulus)
}
