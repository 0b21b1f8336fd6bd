//! The `gearbox-twin fe` summary ([`summary`], [`table`]): each gear's mesh statistics, mass
//! and inertia beside the derived quantities of the parent module and their ISO 6336
//! references, as a struct and as a text table.

use super::{
    HalfWidth, MeshId, MeshStiffness, RootStress, mesh_stiffness, pitch_half_width, pt,
    sun_root_stress,
};
use crate::config::GearboxConfig;
use crate::fe::tables::{GearTables, Tables};
use crate::geometry::GearSet;
use serde::Serialize;

/// Mesh statistics of one gear's tables.
#[derive(Debug, Clone, Serialize)]
pub struct GearStats {
    pub gear: String,
    pub teeth: usize,
    pub nodes: usize,
    pub elements: usize,
    pub equations: usize,
    pub factor_nonzeros: usize,
    pub worst_jacobian_ratio: f64,
    pub roll_samples: usize,
    pub fillet_samples: usize,
    /// Mass [kg] and polar moment of inertia [kg·m²] of the meshed body.
    pub mass: f64,
    pub polar_moment_of_inertia: f64,
    /// Structural compliance of a tooth at its pitch-point roll, loaded tooth and its
    /// neighbours −2…+2 [m/N].
    pub pitch_structural_compliance: Vec<f64>,
}

/// Everything `gearbox-twin fe` prints.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub tables_from_cache: bool,
    pub seconds: f64,
    pub gears: Vec<GearStats>,
    pub stiffness: Vec<MeshStiffness>,
    pub sun_root_stress: RootStress,
    pub half_width: Vec<HalfWidth>,
}

fn gear_stats(t: &GearTables, pitch_roll: f64, density: f64) -> GearStats {
    GearStats {
        gear: t.gear.clone(),
        teeth: t.teeth,
        nodes: t.nodes,
        elements: t.elements,
        equations: t.equations,
        factor_nonzeros: t.factor_nonzeros,
        worst_jacobian_ratio: t.worst_jacobian_ratio,
        roll_samples: t.roll.len(),
        fillet_samples: t.fillet_t.len(),
        mass: t.mass(density),
        polar_moment_of_inertia: t.polar_moment_of_inertia(density),
        pitch_structural_compliance: (-2..=2)
            .map(|k| t.structural_compliance(pt(pitch_roll), pt(pitch_roll), k))
            .collect(),
    }
}

/// Builds the summary from computed or cached tables.
pub fn summary(
    cfg: &GearboxConfig,
    set: &GearSet,
    tables: &Tables,
    from_cache: bool,
    seconds: f64,
) -> Summary {
    let roll = |g: &crate::geometry::Gear, alpha: f64| g.base_radius * alpha.tan();
    let rho = cfg.material.density.si();
    Summary {
        tables_from_cache: from_cache,
        seconds,
        gears: vec![
            gear_stats(
                &tables.sun,
                roll(&set.sun, set.sun_planet.pressure_angle),
                rho,
            ),
            gear_stats(
                &tables.planet,
                roll(&set.planet, set.sun_planet.pressure_angle),
                rho,
            ),
            gear_stats(
                &tables.ring,
                roll(&set.ring, set.ring_planet.pressure_angle),
                rho,
            ),
        ],
        stiffness: vec![
            mesh_stiffness(cfg, set, tables, MeshId::SunPlanet),
            mesh_stiffness(cfg, set, tables, MeshId::RingPlanet),
        ],
        sun_root_stress: sun_root_stress(cfg, set, tables),
        half_width: vec![
            pitch_half_width(cfg, set, tables, MeshId::SunPlanet),
            pitch_half_width(cfg, set, tables, MeshId::RingPlanet),
        ],
    }
}

/// Human-readable table of the summary.
pub fn table(s: &Summary) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "FE influence tables ({} in {:.2} s)\n",
        if s.tables_from_cache {
            "loaded from cache"
        } else {
            "computed"
        },
        s.seconds
    );
    let _ = writeln!(
        o,
        "Mesh            nodes  elements  equations  L nonzeros  worst J-ratio  tooth compliance at pitch [m/N] (teeth -2..+2, structural)"
    );
    for g in &s.gears {
        let c: Vec<String> = g
            .pitch_structural_compliance
            .iter()
            .map(|c| format!("{c:.3e}"))
            .collect();
        let _ = writeln!(
            o,
            "  {:<10} {:>9} {:>9} {:>10} {:>11} {:>14.3}  {}",
            g.gear,
            g.nodes,
            g.elements,
            g.equations,
            g.factor_nonzeros,
            g.worst_jacobian_ratio,
            c.join(" ")
        );
    }
    for g in &s.gears {
        let _ = writeln!(
            o,
            "  {:<10} mass {:.4} kg, polar moment of inertia {:.4e} kg·m² (meshed body over the face width)",
            g.gear, g.mass, g.polar_moment_of_inertia
        );
    }
    let _ = writeln!(
        o,
        "\nStiffness [N/(mm·µm)]      FE single | theoretical c'th·CB  ratio | ISO c' (CM = 0.8)  ratio | FE mean | c_γα from c'th·CB  ratio | c_γα from c' (CM = 0.8)  ratio   (line load, Hertz a)"
    );
    for m in &s.stiffness {
        let _ = writeln!(
            o,
            "  {:<24} {:>9.3} | {:>19.3} {:>6.3} | {:>17.3} {:>6.3} | {:>7.3} | {:>17.3} {:>6.3} | {:>23.3} {:>6.3}   ({:.1} N/mm, a = {:.4} mm; c'th {:.3}, CB {:.3}, εα {:.3})",
            format!("{:?}", m.mesh),
            m.fe_single,
            m.iso_single,
            m.fe_single / m.iso_single,
            m.iso_single_cm,
            m.fe_single / m.iso_single_cm,
            m.fe_mean,
            m.iso_mean,
            m.fe_mean / m.iso_mean,
            m.iso_mean_cm,
            m.fe_mean / m.iso_mean_cm,
            m.line_load_n_per_mm,
            m.half_width * 1e3,
            m.iso_c_th,
            m.iso_c_b,
            m.contact_ratio
        );
    }
    let r = &s.sun_root_stress;
    let _ = writeln!(
        o,
        "\nSun root stress at the worst single-pair load (F = {:.0} N at r = {:.3} mm): FE {:.1} MPa (fillet t = {:.2}); ISO 6336-3 σF0 with YB = 1 {:.1} MPa (YF {:.3}, YS {:.3}), ratio {:.3} (the acceptance: the paper's sun bore is a rigid circle that clamps the rim); with the thin-rim factor YB {:.3} {:.1} MPa, ratio {:.3} (what a thin-rimmed sun on a compliant hub would see)",
        r.force,
        r.worst_radius * 1e3,
        r.fe_stress * 1e-6,
        r.fe_fillet_t,
        r.iso_stress * 1e-6,
        r.iso.y_f,
        r.iso.y_s,
        r.fe_stress / r.iso_stress,
        r.iso.y_b,
        r.iso_stress_thin_rim * 1e-6,
        r.fe_stress / r.iso_stress_thin_rim
    );
    for h in &s.half_width {
        let _ = writeln!(
            o,
            "Contact half-width at the pitch point, {:?}: computed {:.4} mm, Hertz {:.4} mm, ratio {:.4}",
            h.mesh,
            h.computed * 1e3,
            h.hertz * 1e3,
            h.computed / h.hertz
        );
    }
    o
}
