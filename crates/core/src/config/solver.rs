//! The serde structs of the solver and FE sections: time step and integration scheme, the
//! reference tier, and the finite-element settings of the gear bodies.

use crate::units::{Length, Time};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// Internal time step of the dynamic model [s], in [1e-6, 1e-3]
    /// ([`TIME_STEP_RANGE`](super::TIME_STEP_RANGE)).
    pub time_step: Time,
    /// Time integration scheme (docs/model.md, "Time integration"): `hht` (HHT-α, one solve
    /// per step) or a stiffly accurate L-stable SDIRK scheme `sdirk2` / `sdirk3` (2 and 3
    /// stages, one contact LCP per stage).
    #[serde(default)]
    pub scheme: Scheme,
    /// HHT-α parameter of the time integration, in [−1/3, 0]; 0 is Newmark's average
    /// acceleration (the paper's Newmark method), negative values damp high frequencies.
    /// Used by `scheme: hht` only.
    pub hht_alpha: f64,
    /// Contact model (DESIGN.md §3): `realtime` (default) or `reference`.
    #[serde(default)]
    pub tier: Tier,
    /// Settings of the reference tier (ignored by the real-time tier).
    #[serde(default)]
    pub reference: ReferenceTier,
}

/// How the model integrates in time (see [`Solver::scheme`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// HHT-α (Hilber–Hughes–Taylor), second order, one solve and one LCP per step.
    Hht,
    /// SDIRK, 2 stages, order 2, L-stable (Alexander 1977).
    Sdirk2,
    /// SDIRK, 3 stages, order 3, L-stable (Alexander 1977): the default (issue 16).
    #[default]
    Sdirk3,
}

impl Scheme {
    pub const ALL: [Scheme; 3] = [Scheme::Hht, Scheme::Sdirk2, Scheme::Sdirk3];
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Hht => "hht",
            Scheme::Sdirk2 => "sdirk2",
            Scheme::Sdirk3 => "sdirk3",
        }
    }
}

impl std::str::FromStr for Scheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Scheme, String> {
        Scheme::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("scheme `{s}`: valid are `hht`, `sdirk2` and `sdirk3`"))
    }
}

/// How a tooth pair's contact is modelled.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tier {
    /// One contact point per tooth pair on the line of action, with the analytical near field
    /// of a Hertz strip (Weber–Banaschek), linearised about the load the pair carried the step
    /// before. Fast; the default.
    #[default]
    Realtime,
    /// Several contact points across each pair's contact band, each a pressure strip, with the
    /// half-plane (Flamant) near field between them, so that the pressure distribution and
    /// contact width come out of the contact problem (Calyx-style). Offline; validates the
    /// real-time tier.
    Reference,
}

impl Tier {
    pub fn name(self) -> &'static str {
        match self {
            Tier::Realtime => "realtime",
            Tier::Reference => "reference",
        }
    }
}

impl std::str::FromStr for Tier {
    type Err = String;
    fn from_str(s: &str) -> Result<Tier, String> {
        match s {
            "realtime" => Ok(Tier::Realtime),
            "reference" => Ok(Tier::Reference),
            _ => Err(format!("tier `{s}`: valid are `realtime` and `reference`")),
        }
    }
}

/// Discretisation of the reference tier's contact band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReferenceTier {
    /// Contact points (pressure strips) across each tooth pair's band, odd, in [3, 41].
    pub contact_points: i64,
    /// Half-width of the band in units of the Hertz half-width at the mesh's nominal load,
    /// in [1, 6]: wide enough for a pair carrying a few times its nominal share.
    pub band: f64,
}

impl Default for ReferenceTier {
    fn default() -> Self {
        ReferenceTier {
            contact_points: 15,
            band: 2.0,
        }
    }
}

/// 2D idealisation of the gear bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlaneModel {
    /// Plane strain (face width ≫ tooth height), the default.
    Strain,
    /// Plane stress.
    Stress,
}

/// Mesh density and sampling of the FE influence tables (see `fe`). Element counts are per
/// tooth sector of the teeth near the loaded one; the other teeth get about half.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeSettings {
    pub plane: PlaneModel,
    /// Elements across the tooth (tip land to body arc), in [2, 64].
    pub elements_across_tooth: i64,
    /// Elements along each involute flank, in [2, 128].
    pub elements_along_flank: i64,
    /// Elements along each fillet, in [1, 64].
    pub elements_along_fillet: i64,
    /// Elements along each half root land, in [1, 32].
    pub elements_on_root_land: i64,
    /// Elements through the rim on the sector boundary, in [1, 64].
    pub elements_in_rim: i64,
    /// Teeth on each side of the loaded tooth meshed at full density, in [2, 10].
    pub refined_teeth: i64,
    /// Sampled roll positions per flank (load and response points), in [3, 200].
    pub roll_samples: i64,
    /// Sampled points per fillet (stress response points), in [3, 200].
    pub fillet_samples: i64,
    /// Depth under the flank where the FE displacement is read and the half-plane solution
    /// takes over [m], > 0 and ≤ 3 mm.
    pub contact_depth: Length,
}

impl Default for FeSettings {
    fn default() -> Self {
        FeSettings {
            plane: PlaneModel::Strain,
            elements_across_tooth: 12,
            elements_along_flank: 16,
            elements_along_fillet: 8,
            elements_on_root_land: 2,
            elements_in_rim: 8,
            refined_teeth: 3,
            roll_samples: 21,
            fillet_samples: 21,
            contact_depth: Length(0.8e-3),
        }
    }
}
