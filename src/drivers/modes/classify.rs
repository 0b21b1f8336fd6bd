//! Lin & Parker's classes, judged from the mode shapes' kinetic energy, and the grouping of
//! repeated frequencies.
//!
//! With equally spaced, identical planets every mode is one of (Lin & Parker 1999):
//! - rotational (multiplicity 1): the central members rotate and do not translate, and every
//!   planet moves identically in its own radial/tangential frame;
//! - translational (multiplicity 2): the central members translate and do not rotate;
//! - planet (multiplicity N − 3): the central members do not move.
//!
//! Each definition is a quadratic form of the shape that is zero for the class, measured as a
//! fraction of the mode's kinetic energy; a repeated frequency is classed by the mean over its
//! modes, which does not depend on the (arbitrary) basis the eigensolver picks within it.
//! A shape that fits no class within [`super::CLASS_TOLERANCE`] is `mixed` (unequally spaced
//! planets split the degeneracies and mix the classes), with the class it comes closest to.

use super::assembly::{CARRIER, RING, SUN, planet};
use super::{CLASS_TOLERANCE, MULTIPLICITY_TOLERANCE, MemberMotion, ModeGroup};
use serde::Serialize;

/// Lin & Parker's mode classes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeClass {
    Rotational,
    Translational,
    Planet,
    Mixed,
}

impl ModeClass {
    pub fn name(self) -> &'static str {
        match self {
            ModeClass::Rotational => "rotational",
            ModeClass::Translational => "translational",
            ModeClass::Planet => "planet",
            ModeClass::Mixed => "mixed",
        }
    }
}

/// Fractions of a mode's kinetic energy (φᵀ M φ = 1).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct EnergyFractions {
    /// In the rotation of sun, ring and carrier.
    pub central_rotation: f64,
    /// In the translation of sun, ring and carrier.
    pub central_translation: f64,
    /// In the planets.
    pub planets: f64,
    /// In the planets' departure from their mean motion (zero when all move identically).
    pub planet_asymmetry: f64,
}

/// A member's share of a mode's kinetic energy.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberShare {
    pub member: String,
    pub share: f64,
}

/// A mode before grouping.
pub(crate) struct RawMode {
    pub index: usize,
    pub frequency: f64,
    pub rigid: bool,
    pub energy: EnergyFractions,
    pub shares: Vec<f64>,
    pub phi: Vec<f64>,
}

fn member_name(i: usize) -> String {
    match i {
        0 => "carrier".into(),
        1 => "ring".into(),
        2 => "sun".into(),
        _ => format!("planet {}", i - 2),
    }
}

pub(crate) fn energies(phi: &[f64], mass: &[f64], planets: usize) -> EnergyFractions {
    let ke = |i: usize| mass[i] * phi[i] * phi[i];
    let mut e = EnergyFractions::default();
    for base in [CARRIER, RING, SUN] {
        e.central_translation += ke(base) + ke(base + 1);
        e.central_rotation += ke(base + 2);
    }
    for d in 0..3 {
        let mean = (0..planets).map(|n| phi[planet(n) + d]).sum::<f64>() / planets.max(1) as f64;
        for n in 0..planets {
            let i = planet(n) + d;
            e.planets += ke(i);
            e.planet_asymmetry += mass[i] * (phi[i] - mean).powi(2);
        }
    }
    e
}

/// Kinetic energy share of each member: carrier, ring, sun, planet 1…N.
pub(crate) fn member_shares(phi: &[f64], mass: &[f64], planets: usize) -> Vec<f64> {
    let block = |base: usize| (base..base + 3).map(|i| mass[i] * phi[i] * phi[i]).sum();
    [CARRIER, RING, SUN]
        .into_iter()
        .chain((0..planets).map(planet))
        .map(block)
        .collect()
}

pub(crate) fn shape(phi: &[f64], planets: usize) -> Vec<MemberMotion> {
    [CARRIER, RING, SUN]
        .into_iter()
        .chain((0..planets).map(planet))
        .enumerate()
        .map(|(k, base)| MemberMotion {
            member: member_name(k),
            x: phi[base],
            y: phi[base + 1],
            u: phi[base + 2],
        })
        .collect()
}

/// The class a group meets, the class it is nearest to and that class's violation.
fn classify(e: &EnergyFractions) -> (ModeClass, ModeClass, f64) {
    // In order of precedence: a mode with nothing central moving is a planet mode even though
    // it also has no central rotation (translational) or translation (rotational).
    let candidates = [
        (
            ModeClass::Planet,
            e.central_rotation + e.central_translation,
        ),
        (
            ModeClass::Rotational,
            e.central_translation + e.planet_asymmetry,
        ),
        (ModeClass::Translational, e.central_rotation),
    ];
    let (nearest, violation) =
        candidates.iter().fold(
            candidates[0],
            |best, &c| if c.1 < best.1 { c } else { best },
        );
    let class = candidates
        .iter()
        .find(|c| c.1 <= CLASS_TOLERANCE)
        .map_or(ModeClass::Mixed, |c| c.0);
    if class == ModeClass::Mixed {
        (class, nearest, violation)
    } else {
        let v = candidates
            .iter()
            .find(|c| c.0 == class)
            .map_or(0.0, |c| c.1);
        (class, class, v)
    }
}

/// Groups the modes (sorted by frequency) into repeated frequencies and classes each group.
pub(crate) fn group(modes: &[RawMode]) -> Vec<ModeGroup> {
    let mut spans: Vec<Vec<usize>> = Vec::new();
    for (i, m) in modes.iter().enumerate() {
        let joins = spans.last().is_some_and(|s| {
            let prev = &modes[s[s.len() - 1]];
            prev.rigid == m.rigid
                && (m.rigid
                    || (m.frequency - prev.frequency).abs()
                        <= MULTIPLICITY_TOLERANCE * m.frequency.max(prev.frequency))
        });
        match spans.last_mut() {
            Some(s) if joins => s.push(i),
            _ => spans.push(vec![i]),
        }
    }
    spans
        .into_iter()
        .map(|s| {
            let count = s.len() as f64;
            let mut e = EnergyFractions::default();
            let members = modes[s[0]].shares.len();
            let mut shares = vec![0.0; members];
            for &i in &s {
                let m = &modes[i];
                e.central_rotation += m.energy.central_rotation / count;
                e.central_translation += m.energy.central_translation / count;
                e.planets += m.energy.planets / count;
                e.planet_asymmetry += m.energy.planet_asymmetry / count;
                for (a, b) in shares.iter_mut().zip(&m.shares) {
                    *a += b / count;
                }
            }
            let (class, nearest_class, violation) = classify(&e);
            let mut members: Vec<MemberShare> = shares
                .into_iter()
                .enumerate()
                .map(|(k, share)| MemberShare {
                    member: member_name(k),
                    share,
                })
                .collect();
            members.sort_by(|a, b| b.share.total_cmp(&a.share));
            ModeGroup {
                modes: s.iter().map(|&i| modes[i].index).collect(),
                frequency_hz: s.iter().map(|&i| modes[i].frequency).sum::<f64>() / count,
                multiplicity: s.len(),
                rigid_body: modes[s[0]].rigid,
                class,
                nearest_class,
                violation,
                energy: e,
                members,
            }
        })
        .collect()
}
