//! Human-readable table of a derived gear set (the `geometry` and `config check` commands).

use super::{GearSet, Mesh};
use std::fmt::Write;

fn mm(v: f64) -> String {
    format!("{:.4}", v * 1e3)
}

/// The table printed by `gearbox-twin geometry`.
pub fn table(set: &GearSet) -> String {
    let mut s = String::new();
    let r = &set.rack;
    let _ = writeln!(s, "Generating tools");
    let _ = writeln!(
        s,
        "  rack: module {} mm ({:.4} diametral pitch), pressure angle {:.3}°, addendum {} mm, tip radius {} mm",
        mm(r.module),
        r.diametral_pitch,
        r.pressure_angle.to_degrees(),
        mm(r.addendum),
        mm(r.tip_radius)
    );
    let sh = &set.shaper;
    let _ = writeln!(
        s,
        "  ring shaper: {} teeth, shift {:+.4}, outside radius {} mm, tip radius {} mm, cutting centre distance {} mm at {:.3}°",
        sh.teeth,
        sh.profile_shift,
        mm(sh.outside_radius),
        mm(sh.tip_radius),
        mm(sh.cutting_centre_distance),
        sh.cutting_pressure_angle.to_degrees()
    );
    let _ = writeln!(
        s,
        "  base module {} mm, base pitch {} mm",
        mm(set.base_module),
        mm(set.base_pitch)
    );
    let _ = writeln!(
        s,
        "  operating centre distance {} mm\n",
        mm(set.centre_distance)
    );

    let _ = writeln!(s, "Gears [mm]              sun        planet     ring");
    let gears = [&set.sun, &set.planet, &set.ring];
    let row = |s: &mut String, label: &str, f: &dyn Fn(&super::Gear) -> String| {
        let _ = write!(s, "  {label:<20}");
        for g in gears {
            let _ = write!(s, " {:>10}", f(g));
        }
        let _ = writeln!(s);
    };
    row(&mut s, "teeth", &|g| g.teeth.to_string());
    row(&mut s, "profile shift x", &|g| {
        format!("{:+.4}", g.profile_shift)
    });
    row(&mut s, "reference diameter", &|g| {
        mm(2.0 * g.reference_radius)
    });
    row(&mut s, "base diameter", &|g| mm(2.0 * g.base_radius));
    row(&mut s, "tip diameter", &|g| mm(2.0 * g.tip_radius));
    row(&mut s, "form diameter", &|g| mm(2.0 * g.form_radius));
    row(&mut s, "root diameter", &|g| mm(2.0 * g.root_radius));
    row(&mut s, "  listed (Table 1)", &|g| {
        mm(2.0 * g.listed_root_radius)
    });
    row(&mut s, "bore / rim diameter", &|g| mm(2.0 * g.body_radius));
    row(&mut s, "thickness at ref.", &|g| {
        g.tooth_thickness(g.reference_radius)
            .map(mm)
            .unwrap_or_else(|| "-".into())
    });
    let _ = writeln!(s);

    let _ = writeln!(s, "Meshes                  sun–planet  ring–planet");
    let meshes = [&set.sun_planet, &set.ring_planet];
    let mrow = |s: &mut String, label: &str, f: &dyn Fn(&Mesh) -> String| {
        let _ = write!(s, "  {label:<20}");
        for m in meshes {
            let _ = write!(s, " {:>11}", f(m));
        }
        let _ = writeln!(s);
    };
    mrow(&mut s, "pressure angle [°]", &|m| {
        format!("{:.4}", m.pressure_angle.to_degrees())
    });
    mrow(&mut s, "contact ratio", &|m| {
        format!("{:.4}", m.contact_ratio)
    });
    mrow(&mut s, "path of contact [mm]", &|m| mm(m.path_of_contact));
    mrow(&mut s, "backlash [mm]", &|m| mm(m.backlash));
    mrow(&mut s, "planet SAP dia [mm]", &|m| {
        mm(2.0 * m.planet_start_of_active_profile)
    });
    mrow(&mut s, "mate SAP/EAP dia [mm]", &|m| {
        mm(2.0 * m.mate_limit_of_active_profile)
    });
    mrow(
        &mut s,
        "mate tip clear. [mm]",
        &|m| mm(m.mate_tip_clearance),
    );
    mrow(&mut s, "planet tip cl. [mm]", &|m| {
        mm(m.planet_tip_clearance)
    });
    let _ = writeln!(s);

    let _ = writeln!(
        s,
        "Planets    angle [°]   sun-mesh phase  ring-mesh phase  (fractions of a mesh cycle, vs planet 1)"
    );
    for p in &set.planets {
        let _ = writeln!(
            s,
            "  {:<6} {:>10.4}   {:>14.4}  {:>15.4}",
            p.index,
            p.angle.to_degrees(),
            p.sun_mesh_phase,
            p.ring_mesh_phase
        );
    }
    let _ = writeln!(s);
    let k = &set.kinematics;
    let rpm = 60.0 / (2.0 * std::f64::consts::PI);
    let _ = writeln!(s, "Kinematics (ring fixed, sun input, carrier output)");
    let _ = writeln!(
        s,
        "  sun {:.2} rpm, carrier {:.2} rpm, ratio {:.4}",
        k.sun_speed * rpm,
        k.carrier_speed * rpm,
        k.ratio
    );
    let _ = writeln!(
        s,
        "  planet {:.2} rpm relative to the carrier, {:.2} rpm absolute",
        k.planet_speed_relative * rpm,
        k.planet_speed * rpm
    );
    let _ = writeln!(
        s,
        "  mesh frequency {:.3} Hz, carrier revolution {:.5} s",
        k.mesh_frequency, k.carrier_period
    );
    s
}
