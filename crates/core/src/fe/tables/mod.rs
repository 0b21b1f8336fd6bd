//! Influence tables of one gear and of the whole set: the API the `contact` and `model`
//! modules call.
//!
//! For a unit normal line load on tooth 0 at each sampled roll position of either flank, the
//! FE solution gives
//! - the normal displacement (along the inward flank normal, i.e. in the direction a contact
//!   load pushes) at every sampled roll position of both flanks of teeth −2…+2, read at the
//!   depth `h` under the surface (`fe.contact_depth`), where the FE is converged;
//! - the tangential stress at sampled fillet points of both fillets of teeth −2…+2 (the fillet
//!   is traction-free, so it is a principal stress), tension positive.
//!
//! The near-contact part is analytical: on the loaded tooth's loaded flank the surface
//! displacement is the FE value at depth `h` plus the half-plane approach between the surface
//! and depth `h` — Weber–Banaschek under the Hertz strip at the load point, Flamant's line load
//! elsewhere. The FE point load is spread over an element edge, which changes the solution
//! only within about an element of the surface, so the result does not depend on element size.
//!
//! Frames and signs: tooth k's axis is at angle 2πk/z in the gear frame (positive = input
//! rotation direction); [`Flank::Positive`] is the flank at positive angles from the tooth
//! axis. Roll positions are roll lengths ρ = √(r² − r_b²) [m]. A tooth offset is the response
//! tooth minus the loaded tooth. Every tooth has the same tables (rotational periodicity).
//!
//! Units of the API: forces are total forces [N] on the face width `b` (uniform across it);
//! compliances [m/N]; stresses per unit force [Pa/N]. Internally 2D (per unit thickness).
//!
//! Here: the tables' types and the whole set's [`Tables`]; reading one gear's tables is in
//! `lookup`, computing them by FE in `gear_model`.

use super::FeError;
use super::element::{self, PlaneMaterial};
use crate::config::{GearboxConfig, PlaneModel};
use crate::geometry::{Gear, GearSet};
use serde::{Deserialize, Serialize};

mod gear_model;
mod lookup;

pub use gear_model::GearModel;

/// How a contact force is spread over the flank, for the near-contact part of the compliance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadSpread {
    /// A Hertz (elliptic) pressure of this half-width [m] (real-time tier): Weber–Banaschek
    /// within the strip, Flamant's line load outside.
    Hertz { half_width: f64 },
    /// A uniform pressure on a strip of this width [m] centred on the load point (reference
    /// tier: one of several strips across the contact band). Over a Hertz pressure the strips
    /// add up to Weber–Banaschek's approach.
    Strip { width: f64 },
}

/// Which flank of a tooth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Flank {
    /// At positive angles from the tooth axis.
    Positive,
    /// At negative angles (the mirror image).
    Negative,
}

impl Flank {
    pub const BOTH: [Flank; 2] = [Flank::Positive, Flank::Negative];
    fn index(self) -> usize {
        match self {
            Flank::Positive => 0,
            Flank::Negative => 1,
        }
    }
    fn sign(self) -> f64 {
        match self {
            Flank::Positive => 1.0,
            Flank::Negative => -1.0,
        }
    }
}

/// Which gear of the set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GearId {
    Sun,
    Planet,
    Ring,
}

impl GearId {
    pub const ALL: [GearId; 3] = [GearId::Sun, GearId::Planet, GearId::Ring];
    pub fn name(self) -> &'static str {
        match self {
            GearId::Sun => "sun",
            GearId::Planet => "planet",
            GearId::Ring => "ring",
        }
    }
    pub fn gear(self, set: &GearSet) -> &Gear {
        match self {
            GearId::Sun => &set.sun,
            GearId::Planet => &set.planet,
            GearId::Ring => &set.ring,
        }
    }
}

/// Neighbouring teeth on each side of the loaded one that the tables cover.
pub const NEIGHBOURS: i64 = 2;
const TEETH: usize = (2 * NEIGHBOURS + 1) as usize;

/// The 2D material of a configuration.
pub fn plane_material(cfg: &GearboxConfig) -> PlaneMaterial {
    PlaneMaterial {
        youngs_modulus: cfg.material.youngs_modulus.si(),
        poissons_ratio: cfg.material.poissons_ratio,
        plane: match cfg.fe.plane {
            PlaneModel::Strain => element::Plane::Strain,
            PlaneModel::Stress => element::Plane::Stress,
        },
    }
}

/// Tables of one gear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GearTables {
    pub gear: String,
    pub teeth: usize,
    pub internal: bool,
    pub base_radius: f64,
    /// Face width b [m] that the 3D API divides by.
    pub face_width: f64,
    pub youngs_modulus: f64,
    pub poissons_ratio: f64,
    pub plane_strain: bool,
    /// Depth h under the flank where the FE displacement is read [m].
    pub depth: f64,
    /// Sampled roll lengths ρ [m], increasing (form radius → tip for external gears).
    pub roll: Vec<f64>,
    /// Radii of the roll samples [m].
    pub radius: Vec<f64>,
    /// Angle from the tooth axis of the first roll sample [rad].
    pub flank_angle0: f64,
    /// Fillet parameters t ∈ [0, 1] (flank junction → root) of the fillet samples.
    pub fillet_t: Vec<f64>,
    /// Fillet sample positions on tooth 0's positive side [m] (mirror for the negative side).
    pub fillet_position: Vec<[f64; 2]>,
    /// FE displacement at depth per unit line load [m²/N]:
    /// index [[load flank][load roll][tooth offset + 2][response flank][response roll]].
    depth_compliance: Vec<f64>,
    /// Fillet tangential stress per unit line load [1/m]:
    /// [[load flank][load roll][tooth offset + 2][fillet side][fillet point]].
    fillet_stress: Vec<f64>,
    /// Area of the meshed gear body [m²] and its polar second moment about the gear axis
    /// ∫ r² dA [m⁴]: mass = ρ·b·area and polar moment of inertia = ρ·b·polar_area_moment
    /// for the dynamic model (DESIGN.md §3: masses and inertias come from the FE geometry).
    pub area: f64,
    pub polar_area_moment: f64,
    /// Mesh statistics (for reports).
    pub nodes: usize,
    pub elements: usize,
    pub equations: usize,
    pub factor_nonzeros: usize,
    pub worst_jacobian_ratio: f64,
}

/// Sampled flank position: a flank and a roll length ρ [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlankPoint {
    pub flank: Flank,
    pub roll: f64,
}

/// A flank point located in one gear's tables ([`GearTables::locate`]): its position in
/// sample units and the cubic stencil there, worked out once per contact pair and solve
/// rather than at every read of a compliance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TablePoint {
    pub point: FlankPoint,
    position: f64,
    stencil: (usize, [f64; 4]),
}

/// The tables of the whole set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tables {
    /// Hash of the inputs (geometry, mesh settings, material) the tables were computed from.
    pub key: String,
    pub sun: GearTables,
    pub planet: GearTables,
    pub ring: GearTables,
}

impl Tables {
    /// Computes all three gears' tables (sun and planet on one thread, the ring on another).
    pub fn compute(cfg: &GearboxConfig, set: &GearSet) -> Result<Tables, FeError> {
        let material = plane_material(cfg);
        let b = set.face_width;
        let one = |id: GearId| -> Result<GearTables, FeError> {
            GearModel::new(id.gear(set), &cfg.fe, material)?.tables(b)
        };
        let (ring, sp) = std::thread::scope(|s| {
            let ring = s.spawn(|| one(GearId::Ring));
            let sp = (one(GearId::Sun), one(GearId::Planet));
            (ring.join(), sp)
        });
        let ring = ring.map_err(|_| FeError::Input {
            gear: "ring".into(),
            message: "the table computation thread panicked".into(),
        })??;
        Ok(Tables {
            key: super::key::key(cfg, set),
            sun: sp.0?,
            planet: sp.1?,
            ring,
        })
    }

    pub fn gear(&self, id: GearId) -> &GearTables {
        match id {
            GearId::Sun => &self.sun,
            GearId::Planet => &self.planet,
            GearId::Ring => &self.ring,
        }
    }

    /// See [`GearTables::flank_compliance`] [m/N].
    pub fn flank_compliance(
        &self,
        gear: GearId,
        load: FlankPoint,
        at: FlankPoint,
        tooth_offset: i64,
        spread: LoadSpread,
    ) -> f64 {
        self.gear(gear)
            .flank_compliance(load, at, tooth_offset, spread)
    }

    /// See [`GearTables::flank_compliance_at`] [m/N].
    pub fn flank_compliance_at(
        &self,
        gear: GearId,
        load: &TablePoint,
        at: &TablePoint,
        tooth_offset: i64,
        spread: LoadSpread,
    ) -> f64 {
        self.gear(gear)
            .flank_compliance_at(load, at, tooth_offset, spread)
    }

    /// `p` located in `gear`'s tables.
    pub fn locate(&self, gear: GearId, p: FlankPoint) -> TablePoint {
        self.gear(gear).locate(p)
    }

    /// See [`GearTables::fillet_stress`] [Pa/N].
    pub fn fillet_stress(
        &self,
        gear: GearId,
        load: FlankPoint,
        tooth_offset: i64,
        side: Flank,
        point: usize,
    ) -> f64 {
        self.gear(gear)
            .fillet_stress(load, tooth_offset, side, point)
    }
}
