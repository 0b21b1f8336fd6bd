//! The human-readable table of `gearbox-twin modes`.

use super::{Hold, Member, ModalAnalysis, ModeClass, ModeGroup};
use std::fmt::Write;

/// Members whose share of a group's kinetic energy is at least this are listed as dominant.
const DOMINANT_SHARE: f64 = 0.1;

fn hold(h: Hold, unit: &str) -> String {
    match h {
        Hold::Fixed => "fixed".into(),
        Hold::Spring(0.0) => "free".into(),
        Hold::Spring(k) => format!("{k:.4e} {unit}"),
    }
}

fn optional(v: Option<f64>, precision: usize) -> String {
    v.map_or("–".into(), |v| format!("{v:.precision$e}"))
}

fn class(g: &ModeGroup) -> String {
    if g.class == ModeClass::Mixed {
        format!("mixed (~{}, {:.1e})", g.nearest_class.name(), g.violation)
    } else {
        g.class.name().to_string()
    }
}

fn indices(g: &ModeGroup) -> String {
    match (g.modes.first(), g.modes.last()) {
        (Some(a), Some(b)) if a != b => format!("{a}–{b}"),
        (Some(a), _) => a.to_string(),
        _ => String::new(),
    }
}

/// The members that carry at least [`DOMINANT_SHARE`] of a group's kinetic energy, largest
/// first; planets that share alike (within 2 points) are one entry.
fn dominant(g: &ModeGroup) -> Vec<String> {
    let planets: Vec<f64> = g
        .members
        .iter()
        .filter(|m| m.member.starts_with("planet"))
        .map(|m| m.share)
        .collect();
    let (lo, hi) = planets
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &s| (a.min(s), b.max(s)));
    let alike = planets.len() > 1 && hi - lo < 0.02;
    let mut items: Vec<(f64, String)> = g
        .members
        .iter()
        .filter(|m| !(alike && m.member.starts_with("planet")) && m.share >= DOMINANT_SHARE)
        .map(|m| (m.share, format!("{} {:.0}%", m.member, m.share * 100.0)))
        .collect();
    let total: f64 = planets.iter().sum();
    if alike && total >= DOMINANT_SHARE {
        items.push((
            total,
            format!(
                "planets {:.0}% ({} × {:.0}%)",
                total * 100.0,
                planets.len(),
                total * 100.0 / planets.len() as f64
            ),
        ));
    }
    items.sort_by(|a, b| b.0.total_cmp(&a.0));
    items.into_iter().map(|(_, s)| s).collect()
}

/// Table of the parameters and of the modes, one line per (repeated) frequency.
pub fn table(a: &ModalAnalysis) -> String {
    let p = &a.parameters;
    let src = |k: &str| p.sources.get(k).cloned().unwrap_or_default();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Natural modes of {}: lumped model (Lin & Parker 1999) about the mean operating state,\n\
         gyroscopic and centripetal terms ignored; {} free coordinates of {}.\n",
        a.gearbox,
        a.degrees_of_freedom,
        9 + 3 * p.planet_angles.len()
    );
    let _ = writeln!(
        o,
        "  mesh stiffness   sun–planet {:.4e} N/m, ring–planet {:.4e} N/m   [{}]",
        p.sun_planet_stiffness,
        p.ring_planet_stiffness,
        src("mesh_stiffness")
    );
    let _ = writeln!(
        o,
        "  pressure angles  sun–planet {:.3}°, ring–planet {:.3}°   [{}]",
        p.sun_pressure_angle.to_degrees(),
        p.ring_pressure_angle.to_degrees(),
        src("pressure_angles")
    );
    let angles: Vec<String> = p
        .planet_angles
        .iter()
        .map(|a| format!("{:.3}°", a.to_degrees()))
        .collect();
    let _ = writeln!(
        o,
        "  planets at       {} ({})   [{}]",
        angles.join(", "),
        if a.equally_spaced {
            "equally spaced"
        } else {
            "not equally spaced: repeated frequencies split, each class is checked"
        },
        src("planet_angles")
    );
    let _ = writeln!(
        o,
        "\n  member   mass [kg]  inertia [kg·m²]  radius [mm]  translational        torsional              source (support; masses)"
    );
    let members: [(&str, &Member); 4] = [
        ("sun", &p.sun),
        ("ring", &p.ring),
        ("carrier", &p.carrier),
        ("planet", &p.planet),
    ];
    for (name, m) in members {
        let _ = writeln!(
            o,
            "  {:<8} {:>9} {:>16} {:>12.3} {:<20} {:<22} {}; {}",
            name,
            optional(m.mass, 3),
            optional(m.polar_moment_of_inertia, 3),
            m.radius * 1e3,
            hold(m.translational, "N/m"),
            hold(m.torsional, "N·m/rad"),
            src(&format!("supports.{name}")),
            src(&format!("masses.{name}")),
        );
    }
    let _ = writeln!(
        o,
        "\n  modes  frequency [Hz]  class                          mult  dominant members (share of kinetic energy)"
    );
    for g in &a.groups {
        let dominant = dominant(g).join(", ");
        let _ = writeln!(
            o,
            "  {:<6} {:>14.3}  {:<30} {:>4}  {}{}",
            indices(g),
            g.frequency_hz,
            class(g),
            g.multiplicity,
            if g.rigid_body { "rigid body; " } else { "" },
            dominant
        );
    }
    let count = |c: ModeClass| a.groups.iter().filter(|g| g.class == c).count();
    let _ = writeln!(
        o,
        "\n  {} frequencies: {} rotational, {} translational, {} planet, {} mixed; {} rigid-body modes",
        a.groups.len(),
        count(ModeClass::Rotational),
        count(ModeClass::Translational),
        count(ModeClass::Planet),
        count(ModeClass::Mixed),
        a.modes.iter().filter(|m| m.rigid_body).count()
    );
    o
}
