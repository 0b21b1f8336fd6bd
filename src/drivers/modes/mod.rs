//! Natural frequencies and mode shapes of the gear set linearised about its mean operating
//! state (`gearbox-twin modes`, issue 5), in the lumped-parameter form of Lin & Parker 1999
//! (J. Vib. Acoust. 121:316, "Analytical characterization of the unique properties of planetary
//! gear free vibration"), and their classification as rotational, translational or planet modes.
//!
//! The model: carrier, ring and sun (x, y, u = r·θ each) and N planets (radial, tangential,
//! u), coupled by the mean mesh stiffnesses along the lines of action and by the bearings
//! (`assembly` has the equations). As in Lin & Parker's basic model the gyroscopic and
//! centripetal terms of the carrier rotation are left out: the frequencies are those of the
//! non-rotating set. (The dynamic model, in the fixed frame with lines of action that turn with
//! the carrier, has them implicitly; at 1620 rpm they are of order 2Ω/ω ≤ 1.3%, docs/modes.md.)
//!
//! Defaults are the dynamic model (`crate::model`): the FE mean mesh stiffness of each mesh
//! (`fe::report::mesh_stiffness`), the FE masses and inertias (`model::body_masses`), the
//! `bearings:` section, the ring held at its rim, the carrier's rotation held, the sun's
//! rotation on its (zero) rotational bearing, the geometry's operating pressure angles and
//! planet angles. The config's `modes:` section overrides any of them
//! (`config::modes::ModesSettings`).
//!
//! The symmetric generalised eigenproblem K φ = ω² M φ on the free coordinates is solved as a
//! standard one through the Cholesky factor of M (M = L Lᵀ, A = L⁻¹ K L⁻ᵀ): M is diagonal unless
//! planet pins are held (then the planets' masses ride on the carrier's coordinates).

mod assembly;
mod classify;
pub mod report;

pub use classify::{EnergyFractions, MemberShare, ModeClass};

use crate::config::GearboxConfig;
use crate::config::modes::{Restraint, RestraintQuantity, Support};
use crate::fe::iso6336::STIFFNESS_UNIT;
use crate::fe::report::{MeshId, mesh_stiffness};
use crate::fe::tables::Tables;
use crate::geometry::{GearSet, GeometryError};
use crate::model::{MassProperties, body_masses};
use serde::{Serialize, Serializer};
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Relative frequency difference below which modes count as one repeated frequency.
pub const MULTIPLICITY_TOLERANCE: f64 = 1e-6;
/// Fraction of a mode's kinetic energy that may violate a class's definition (round-off of an
/// exact class is ~1e-25; the 4-planet preset's near-classes violate by ~1e-4–1e-2).
pub const CLASS_TOLERANCE: f64 = 1e-6;
/// Eigenvalues below this fraction of the largest are rigid-body (zero-frequency) modes.
pub const RIGID_BODY_TOLERANCE: f64 = 1e-10;

/// Why the modal model could not be built or solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(
        "the FE tables were computed for other inputs (key {tables}, configuration {config}); recompute them"
    )]
    StaleTables { tables: String, config: String },
    #[error(
        "modes: `{field}` comes from the FE tables by default; give it in the config's `modes:` section or compute the tables"
    )]
    NeedsTables { field: &'static str },
    #[error(
        "modes: `{field}` is needed (that member moves) and was neither given nor available from the FE tables"
    )]
    MissingMass { field: String },
    #[error(
        "modes: every coordinate is held (check `modes.supports`): there is nothing to vibrate"
    )]
    NothingFree,
    #[error("modes: the mass matrix of the free coordinates is not positive definite")]
    SingularMass,
    #[error("modes: the eigenproblem gave a non-finite value (check the stiffnesses)")]
    NonFinite,
}

/// How a member (or its rotation) is held, SI: N/m for translation, N·m/rad for rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hold {
    Fixed,
    Spring(f64),
}

impl Serialize for Hold {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Hold::Fixed => s.serialize_str("fixed"),
            Hold::Spring(k) => s.serialize_f64(*k),
        }
    }
}

impl<Q: RestraintQuantity> From<Restraint<Q>> for Hold {
    fn from(r: Restraint<Q>) -> Hold {
        match r.stiffness() {
            None => Hold::Fixed,
            Some(k) => Hold::Spring(k),
        }
    }
}

/// One member of the lumped model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Member {
    /// [kg]; `None` only when not given, not available and not needed (the member is held).
    pub mass: Option<f64>,
    /// About its own axis [kg·m²]; `None` as for the mass.
    pub polar_moment_of_inertia: Option<f64>,
    /// Radius of u = r·θ [m]: the base radius of sun, ring and planet, the centre distance of
    /// the carrier (so that the mesh deflections are Lin & Parker's).
    pub radius: f64,
    /// Translation (isotropic, x and y) [N/m]; for the planets their bearing on the pin.
    pub translational: Hold,
    /// Rotation [N·m/rad]; for the planets relative to the carrier.
    pub torsional: Hold,
}

/// Every parameter of the lumped model, SI, with where each came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalParameters {
    pub sun: Member,
    pub ring: Member,
    pub carrier: Member,
    /// Each planet (identical planets).
    pub planet: Member,
    /// Mean mesh stiffness of each sun–planet and each ring–planet mesh [N/m].
    pub sun_planet_stiffness: f64,
    pub ring_planet_stiffness: f64,
    /// Pressure angles α_s, α_r of the lines of action [rad].
    pub sun_pressure_angle: f64,
    pub ring_pressure_angle: f64,
    /// Planet angles ψ_n in the carrier frame [rad].
    pub planet_angles: Vec<f64>,
    /// Parameter group → source ("modes" for the config's override, "fe", "bearings.sun", ...).
    pub sources: BTreeMap<&'static str, String>,
}

/// Motion of one member in a mode shape (mass-normalised: φᵀ M φ = 1 [kg], so lengths are
/// per √kg). For the planets x and y are radial and tangential at the pin; u = r·θ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberMotion {
    pub member: String,
    pub x: f64,
    pub y: f64,
    pub u: f64,
}

/// One natural mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// 1-based, in increasing frequency.
    pub index: usize,
    /// [Hz]; exactly 0 for a rigid-body mode.
    pub frequency_hz: f64,
    pub rigid_body: bool,
    /// Index of its group (of repeated frequencies) in [`ModalAnalysis::groups`].
    pub group: usize,
    pub energy: EnergyFractions,
    /// Every member, also the held ones (zero motion). Within a repeated frequency the basis
    /// is arbitrary; the group's energies and shares are not.
    pub shape: Vec<MemberMotion>,
}

/// Modes of one (repeated) frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeGroup {
    /// Indices of its modes.
    pub modes: Vec<usize>,
    /// Mean frequency of its modes [Hz].
    pub frequency_hz: f64,
    pub multiplicity: usize,
    pub rigid_body: bool,
    /// The class whose definition the whole group meets (within [`CLASS_TOLERANCE`]), or
    /// `mixed`.
    pub class: ModeClass,
    /// The class the group comes closest to, and the fraction of kinetic energy that violates
    /// it (below [`CLASS_TOLERANCE`] when `class` is that class).
    pub nearest_class: ModeClass,
    pub violation: f64,
    /// Mean over the group's modes (invariant to the basis of a repeated frequency).
    pub energy: EnergyFractions,
    /// Share of the kinetic energy of each member, largest first.
    pub members: Vec<MemberShare>,
}

/// The result of `gearbox-twin modes`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalAnalysis {
    pub gearbox: String,
    pub parameters: ModalParameters,
    /// Whether the planets are equally spaced (Lin & Parker's classes are exact only then).
    pub equally_spaced: bool,
    /// Number of free coordinates (3(N+3) minus the held ones) and their names.
    pub degrees_of_freedom: usize,
    pub coordinates: Vec<String>,
    pub modes: Vec<Mode>,
    pub groups: Vec<ModeGroup>,
}

fn mesh_mean(
    cfg: &GearboxConfig,
    set: &GearSet,
    tables: Option<&Tables>,
    id: MeshId,
) -> Option<f64> {
    // The FE report gives the mean over a mesh cycle per unit face width in N/(mm·µm).
    tables.map(|t| mesh_stiffness(cfg, set, t, id).fe_mean * STIFFNESS_UNIT * set.face_width)
}

/// Where a group of values came from: the override, the default, or both.
fn source(given: usize, of: usize, default: &str) -> String {
    match given {
        0 => default.to_string(),
        g if g == of => "modes".to_string(),
        _ => format!("modes, else {default}"),
    }
}

/// The parameters of `cfg`'s modal model. `tables` (computed for `cfg`) supply the defaults
/// that come from the FE; without them every such value needed must be in `modes:`.
pub fn parameters(
    cfg: &GearboxConfig,
    set: &GearSet,
    tables: Option<&Tables>,
) -> Result<ModalParameters, ModesError> {
    if let Some(t) = tables {
        let key = crate::fe::key::key(cfg, set);
        if key != t.key {
            return Err(ModesError::StaleTables {
                tables: t.key.clone(),
                config: key,
            });
        }
    }
    let m = &cfg.modes;
    let mut sources = BTreeMap::new();
    let fe = tables.map(|t| body_masses(cfg, t));

    let stiffness = |given: Option<f64>, id: MeshId, field: &'static str| {
        given
            .or_else(|| mesh_mean(cfg, set, tables, id))
            .ok_or(ModesError::NeedsTables { field })
    };
    let ksp = m.mesh_stiffness.sun_planet.map(|k| k.si());
    let krp = m.mesh_stiffness.ring_planet.map(|k| k.si());
    let sun_planet_stiffness =
        stiffness(ksp, MeshId::SunPlanet, "modes.mesh_stiffness.sun_planet")?;
    let ring_planet_stiffness =
        stiffness(krp, MeshId::RingPlanet, "modes.mesh_stiffness.ring_planet")?;
    let given = [ksp, krp].iter().filter(|k| k.is_some()).count();
    sources.insert(
        "mesh_stiffness",
        source(given, 2, "fe (mean over a mesh cycle)"),
    );

    let pa = &m.pressure_angles;
    let given = [pa.sun_planet, pa.ring_planet]
        .iter()
        .filter(|a| a.is_some())
        .count();
    sources.insert("pressure_angles", source(given, 2, "geometry (operating)"));
    let sun_pressure_angle = pa
        .sun_planet
        .map_or(set.sun_planet.pressure_angle, |a| a.si());
    let ring_pressure_angle = pa
        .ring_planet
        .map_or(set.ring_planet.pressure_angle, |a| a.si());

    let planet_angles: Vec<f64> = match &m.planet_angles {
        Some(a) => a.iter().map(|a| a.si()).collect(),
        None => set.planets.iter().map(|p| p.angle).collect(),
    };
    sources.insert(
        "planet_angles",
        source(m.planet_angles.is_some() as usize, 1, "layout"),
    );

    // Supports: the override per part, else the dynamic model's.
    let b = &cfg.bearings;
    let spring = |k: f64| Hold::Spring(k);
    let defaults = [
        (
            "supports.sun",
            m.supports.sun,
            spring(b.sun.translational_stiffness.si()),
            spring(b.sun.rotational_stiffness.si()),
            "bearings.sun",
        ),
        (
            "supports.ring",
            m.supports.ring,
            Hold::Fixed,
            Hold::Fixed,
            "held at its rim (model)",
        ),
        (
            "supports.carrier",
            m.supports.carrier,
            b.carrier
                .bearing()
                .map_or(Hold::Fixed, |c| spring(c.translational_stiffness.si())),
            Hold::Fixed,
            "bearings.carrier, rotation held (model)",
        ),
        (
            "supports.planet",
            m.supports.planet,
            spring(b.planet.translational_stiffness.si()),
            spring(b.planet.rotational_stiffness.si()),
            "bearings.planet",
        ),
    ];
    let mut holds = Vec::with_capacity(4);
    for (name, given, trans, tors, default) in defaults {
        let s = given.unwrap_or(Support::default());
        let n = s.translational.is_some() as usize + s.torsional.is_some() as usize;
        sources.insert(name, source(n, 2, default));
        holds.push((
            s.translational.map_or(trans, Hold::from),
            s.torsional.map_or(tors, Hold::from),
        ));
    }

    let carrier_cfg = cfg.carrier.map(|c| MassProperties {
        mass: c.mass.si(),
        polar_moment_of_inertia: c.polar_moment_of_inertia.si(),
    });
    // (field, given, default, its source, what to say when there is no default)
    let no_tables = "not available (no FE tables)";
    let masses = [
        (
            "masses.sun",
            m.masses.sun,
            fe.map(|f| f.sun),
            "fe",
            no_tables,
        ),
        (
            "masses.ring",
            m.masses.ring,
            fe.map(|f| f.ring),
            "fe",
            no_tables,
        ),
        (
            "masses.carrier",
            m.masses.carrier,
            carrier_cfg,
            "carrier",
            "none (the carrier is held: bearings.carrier: fixed)",
        ),
        (
            "masses.planet",
            m.masses.planet,
            fe.map(|f| f.planet),
            "fe",
            no_tables,
        ),
    ];
    let radii = [
        set.sun.base_radius,
        set.ring.base_radius,
        set.centre_distance,
        set.planet.base_radius,
    ];
    let mut members = Vec::with_capacity(4);
    for (((name, given, default, default_name, absent), radius), (translational, torsional)) in
        masses.into_iter().zip(radii).zip(holds)
    {
        let g = given.unwrap_or_default();
        let n = g.mass.is_some() as usize + g.polar_moment_of_inertia.is_some() as usize;
        let default_name = if default.is_some() {
            default_name
        } else {
            absent
        };
        sources.insert(name, source(n, 2, default_name));
        members.push(Member {
            mass: g.mass.map(|v| v.si()).or(default.map(|d| d.mass)),
            polar_moment_of_inertia: g
                .polar_moment_of_inertia
                .map(|v| v.si())
                .or(default.map(|d| d.polar_moment_of_inertia)),
            radius,
            translational,
            torsional,
        });
    }
    let [sun, ring, carrier, planet] = [members[0], members[1], members[2], members[3]];
    Ok(ModalParameters {
        sun,
        ring,
        carrier,
        planet,
        sun_planet_stiffness,
        ring_planet_stiffness,
        sun_pressure_angle,
        ring_pressure_angle,
        planet_angles,
        sources,
    })
}

/// Whether the modal model of `cfg` needs the FE tables (some value it uses is not in `modes:`).
pub fn needs_tables(cfg: &GearboxConfig, set: &GearSet) -> bool {
    matches!(
        parameters(cfg, set, None).and_then(|p| assembly::assemble(&p).map(|_| ())),
        Err(ModesError::NeedsTables { .. } | ModesError::MissingMass { .. })
    )
}

/// Whether the angles are equally spaced around the carrier (to 1e-9 rad).
pub fn equally_spaced(angles: &[f64]) -> bool {
    let n = angles.len();
    if n < 2 {
        return true;
    }
    let mut a: Vec<f64> = angles.iter().map(|a| a.rem_euclid(2.0 * PI)).collect();
    a.sort_by(f64::total_cmp);
    let step = 2.0 * PI / n as f64;
    (0..n).all(|i| {
        let next = if i + 1 < n { a[i + 1] } else { a[0] + 2.0 * PI };
        (next - a[i] - step).abs() < 1e-9
    })
}

/// Natural frequencies, mode shapes and classes of the lumped model `p`.
pub fn analyse(gearbox: &str, p: &ModalParameters) -> Result<ModalAnalysis, ModesError> {
    let sys = assembly::assemble(p)?;
    let t = &sys.transform;
    let m_full = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&sys.mass));
    let m = t.transpose() * &m_full * t;
    let k = t.transpose() * &sys.stiffness * t;
    let chol = nalgebra::Cholesky::new(m).ok_or(ModesError::SingularMass)?;
    let l = chol.l();
    // A = L⁻¹ K L⁻ᵀ, symmetrised against round-off.
    let x = l
        .solve_lower_triangular(&k)
        .ok_or(ModesError::SingularMass)?;
    let a = l
        .solve_lower_triangular(&x.transpose())
        .ok_or(ModesError::SingularMass)?;
    let a = (&a + a.transpose()) * 0.5;
    if a.iter().any(|v| !v.is_finite()) {
        return Err(ModesError::NonFinite);
    }
    let eig = nalgebra::SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let lambda_max = eig.eigenvalues.iter().fold(0.0_f64, |a, &v| a.max(v.abs()));
    let lt = l.transpose();
    let np = p.planet_angles.len();
    let mut raw = Vec::with_capacity(order.len());
    for (rank, &i) in order.iter().enumerate() {
        let lambda = eig.eigenvalues[i];
        // φ_r = L⁻ᵀ v is M-orthonormal; the full shape is T φ_r.
        let phi_r = lt
            .solve_upper_triangular(&eig.eigenvectors.column(i).clone_owned())
            .ok_or(ModesError::SingularMass)?;
        let mut phi: Vec<f64> = (t * phi_r).iter().copied().collect();
        // Sign: the largest component positive, so that the output is reproducible.
        let big = phi
            .iter()
            .fold(0.0_f64, |a, &v| if v.abs() > a.abs() { v } else { a });
        if big < 0.0 {
            phi.iter_mut().for_each(|v| *v = -*v);
        }
        let rigid = lambda <= RIGID_BODY_TOLERANCE * lambda_max;
        let frequency = if rigid {
            0.0
        } else {
            lambda.sqrt() / (2.0 * PI)
        };
        if !frequency.is_finite() || phi.iter().any(|v| !v.is_finite()) {
            return Err(ModesError::NonFinite);
        }
        raw.push(classify::RawMode {
            index: rank + 1,
            frequency,
            rigid,
            energy: classify::energies(&phi, &sys.mass, np),
            shares: classify::member_shares(&phi, &sys.mass, np),
            phi,
        });
    }
    let groups = classify::group(&raw);
    let mut modes = Vec::with_capacity(raw.len());
    for (g, group) in groups.iter().enumerate() {
        for &i in &group.modes {
            let r = &raw[i - 1];
            modes.push(Mode {
                index: r.index,
                frequency_hz: r.frequency,
                rigid_body: r.rigid,
                group: g,
                energy: r.energy,
                shape: classify::shape(&r.phi, np),
            });
        }
    }
    Ok(ModalAnalysis {
        gearbox: gearbox.to_string(),
        parameters: p.clone(),
        equally_spaced: equally_spaced(&p.planet_angles),
        degrees_of_freedom: sys.retained.len(),
        coordinates: sys.retained,
        modes,
        groups,
    })
}

/// `gearbox-twin modes`: the modal analysis of `cfg` with its FE tables (if it needs them).
pub fn run(cfg: &GearboxConfig, tables: Option<&Tables>) -> Result<ModalAnalysis, ModesError> {
    let set = GearSet::new(cfg)?;
    let p = parameters(cfg, &set, tables)?;
    analyse(&cfg.name, &p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lumped(planet: (Hold, Hold), carrier_torsion: Hold) -> ModalParameters {
        let member = |mass: f64, inertia: f64, radius: f64, t: Hold, r: Hold| Member {
            mass: Some(mass),
            polar_moment_of_inertia: Some(inertia),
            radius,
            translational: t,
            torsional: r,
        };
        ModalParameters {
            sun: member(0.4, 5e-4, 0.035, Hold::Spring(1e8), Hold::Spring(0.0)),
            ring: member(2.3, 5e-2, 0.13, Hold::Spring(1e8), Hold::Spring(1e7)),
            carrier: member(5.0, 5e-2, 0.089, Hold::Spring(1e8), carrier_torsion),
            planet: member(0.7, 1e-3, 0.046, planet.0, planet.1),
            sun_planet_stiffness: 5e8,
            ring_planet_stiffness: 5e8,
            sun_pressure_angle: 24.6_f64.to_radians(),
            ring_pressure_angle: 20.2_f64.to_radians(),
            planet_angles: vec![0.0, 2.0, 4.0],
            sources: BTreeMap::new(),
        }
    }

    fn frequencies(p: &ModalParameters) -> Vec<f64> {
        analyse("test", p)
            .unwrap()
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .collect()
    }

    /// TEST GOAL: a held planet pin or planet rotation (a constraint on the planet's
    /// coordinates in terms of the carrier's) is the limit of a stiff spring. Reference: the
    /// same model with a 1e6 times stiffer spring than the meshes; tolerance 1e-3 relative on
    /// every remaining frequency (the stiff spring's own modes are far above and dropped).
    #[test]
    fn held_planets_are_the_limit_of_stiff_springs() {
        for carrier in [Hold::Spring(3e5), Hold::Fixed] {
            let held = frequencies(&lumped((Hold::Fixed, Hold::Fixed), carrier));
            let stiff = frequencies(&lumped((Hold::Spring(5e14), Hold::Spring(5e11)), carrier));
            assert_eq!(stiff.len(), held.len() + 9);
            for (a, b) in held.iter().zip(&stiff) {
                assert!((a / b - 1.0).abs() < 1e-3, "held {a} Hz, stiff {b} Hz");
            }
            // Held pins, free planet rotation.
            let held = frequencies(&lumped((Hold::Fixed, Hold::Spring(0.0)), carrier));
            let stiff = frequencies(&lumped((Hold::Spring(5e14), Hold::Spring(0.0)), carrier));
            assert_eq!(stiff.len(), held.len() + 6);
            for (a, b) in held.iter().zip(&stiff) {
                assert!((a / b - 1.0).abs() < 1e-3, "held {a} Hz, stiff {b} Hz");
            }
        }
    }

    #[test]
    fn equal_spacing_is_recognised_in_any_order() {
        assert!(equally_spaced(&[0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0]));
        assert!(equally_spaced(&[PI, 0.5 * PI, 0.0, 1.5 * PI]));
        assert!(!equally_spaced(&[0.0, 1.5957, PI, 4.7373]));
        assert!(equally_spaced(&[1.0]));
    }
}
