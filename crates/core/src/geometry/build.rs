//! How [`GearSet::new`](super::GearSet::new) builds the set from the configuration: each gear
//! from its generating tool and profile shift, the two meshes (path of contact, contact ratio,
//! clearances), and the planets' assembly, mesh phasing and clearance.

use super::profile;
use super::{
    ASSEMBLY_TOLERANCE, Gear, GearKind, GeometryError, Mesh, Planet, Rack, Shaper, ToothProfile,
    inv, inv_inverse,
};
use crate::config::GearboxConfig;
use std::f64::consts::PI;

pub(super) fn external_gear(
    name: &'static str,
    data: &crate::config::ExternalGear,
    x: f64,
    mb: f64,
    rack: &Rack,
) -> Result<Gear, GeometryError> {
    let z = data.teeth as f64;
    let m0 = rack.module;
    let r0 = z * m0 / 2.0;
    let rb = z * mb / 2.0;
    let ra = data.outer_diameter.si() / 2.0;
    // Half tooth angle at the base circle: s0/(2 r0) + inv α0, s0 = m0(π/2 + 2x tan α0).
    let psi_b = (PI / 2.0 + 2.0 * x * rack.pressure_angle.tan()) / z + inv(rack.pressure_angle);
    let profile = ToothProfile::rack_generated(profile::RackGeneration {
        teeth: data.teeth as usize,
        reference_radius: r0,
        base_radius: rb,
        base_half_angle: psi_b,
        tip_radius: ra,
        profile_shift: x,
        rack,
    })
    .map_err(|message| GeometryError::Gear {
        gear: name,
        message,
    })?;
    let gear = Gear {
        name,
        kind: GearKind::External,
        teeth: data.teeth as usize,
        profile_shift: x,
        reference_radius: r0,
        base_radius: rb,
        tip_radius: ra,
        root_radius: profile.root_radius(),
        form_radius: profile.form_radius(),
        body_radius: data.bore_diameter.si() / 2.0,
        listed_root_radius: data.root_diameter.si() / 2.0,
        base_half_angle: psi_b,
        profile,
    };
    let tip_half = gear.half_angle_unchecked((rb / ra).min(1.0).acos());
    if tip_half <= 0.0 {
        return Err(GeometryError::Gear {
            gear: name,
            message: format!(
                "the teeth are pointed below the outer diameter {:.3} mm",
                ra * 2e3
            ),
        });
    }
    Ok(gear)
}

pub(super) fn ring_gear(
    cfg: &GearboxConfig,
    xr: f64,
    mb: f64,
    rack: &Rack,
) -> Result<(Gear, Shaper), GeometryError> {
    let data = &cfg.gears.ring;
    let sc = &cfg.cutters.ring_shaper;
    let (z, z0) = (data.teeth as f64, sc.teeth as f64);
    let (m0, alpha0) = (rack.module, rack.pressure_angle);
    let r0 = z * m0 / 2.0;
    let rb = z * mb / 2.0;
    // Ring space half angle at the base circle: e0/(2 r0) + inv α0, e0 = m0(π/2 + 2 x_r tan α0).
    let eta_b = (PI / 2.0 + 2.0 * xr * alpha0.tan()) / z + inv(alpha0);
    // Tight cutting engagement of shaper (x0) and ring (x_r): x_r − x0 = (z − z0)(inv α_w0 − inv α0)/(2 tan α0).
    let inv_w0 = inv(alpha0) + 2.0 * alpha0.tan() * (xr - sc.profile_shift) / (z - z0);
    if inv_w0 <= 0.0 {
        return Err(GeometryError::Gear {
            gear: "ring",
            message:
                "the shaper cannot cut this profile shift: cutting pressure angle would be ≤ 0"
                    .into(),
        });
    }
    let alpha_w0 = inv_inverse(inv_w0);
    let rb0 = z0 * mb / 2.0;
    let a0 = (rb - rb0) / alpha_w0.cos();
    let shaper = Shaper {
        teeth: sc.teeth as usize,
        profile_shift: sc.profile_shift,
        outside_radius: z0 * m0 / 2.0 + m0 * (sc.addendum_coefficient + sc.profile_shift),
        tip_radius: sc.tip_radius_coefficient * m0,
        cutting_centre_distance: a0,
        cutting_pressure_angle: alpha_w0,
    };
    let profile = ToothProfile::shaper_generated(profile::ShaperGeneration {
        ring_teeth: data.teeth as usize,
        ring_base_radius: rb,
        ring_space_base_half_angle: eta_b,
        ring_minor_radius: data.minor_diameter.si() / 2.0,
        shaper: &shaper,
        shaper_base_radius: rb0,
        shaper_base_half_angle: (PI / 2.0 + 2.0 * sc.profile_shift * alpha0.tan()) / z0
            + inv(alpha0),
    })
    .map_err(|message| GeometryError::Gear {
        gear: "ring",
        message,
    })?;
    let gear = Gear {
        name: "ring",
        kind: GearKind::Internal,
        teeth: data.teeth as usize,
        profile_shift: xr,
        reference_radius: r0,
        base_radius: rb,
        tip_radius: data.minor_diameter.si() / 2.0,
        root_radius: profile.root_radius(),
        form_radius: profile.form_radius(),
        body_radius: data.outer_diameter.si() / 2.0,
        listed_root_radius: data.root_diameter.si() / 2.0,
        base_half_angle: eta_b,
        profile,
    };
    Ok((gear, shaper))
}

/// Roll length (distance from the base-circle tangent point along the line of action) at radius r.
fn roll(r: f64, rb: f64) -> f64 {
    (r * r - rb * rb).max(0.0).sqrt()
}

pub(super) fn external_mesh(
    sun: &Gear,
    planet: &Gear,
    a: f64,
    alpha: f64,
    backlash: f64,
    mb: f64,
) -> Mesh {
    let pb = PI * mb;
    let ls = roll(sun.tip_radius, sun.base_radius);
    let lp = roll(planet.tip_radius, planet.base_radius);
    let line = a * alpha.sin();
    let path = ls + lp - line;
    let planet_sap = (planet.base_radius.powi(2) + (line - ls).powi(2)).sqrt();
    let sun_sap = (sun.base_radius.powi(2) + (line - lp).powi(2)).sqrt();
    Mesh {
        name: "sun–planet",
        pressure_angle: alpha,
        planet_pitch_radius: planet.base_radius / alpha.cos(),
        contact_ratio: path / pb,
        path_of_contact: path,
        backlash,
        planet_start_of_active_profile: planet_sap,
        mate_limit_of_active_profile: sun_sap,
        mate_tip_clearance: a - sun.tip_radius - planet.root_radius,
        planet_tip_clearance: a - planet.tip_radius - sun.root_radius,
    }
}

pub(super) fn internal_mesh(
    ring: &Gear,
    planet: &Gear,
    a: f64,
    alpha: f64,
    backlash: f64,
    mb: f64,
) -> Mesh {
    let pb = PI * mb;
    let lr = roll(ring.tip_radius, ring.base_radius);
    let lp = roll(planet.tip_radius, planet.base_radius);
    let line = a * alpha.sin();
    // Ring roll length − planet roll length = a sin α along the common line of action.
    let path = lp - lr + line;
    let planet_sap = (planet.base_radius.powi(2) + (lr - line).powi(2)).sqrt();
    let ring_eap = (ring.base_radius.powi(2) + (lp + line).powi(2)).sqrt();
    Mesh {
        name: "ring–planet",
        pressure_angle: alpha,
        planet_pitch_radius: planet.base_radius / alpha.cos(),
        contact_ratio: path / pb,
        path_of_contact: path,
        backlash,
        planet_start_of_active_profile: planet_sap,
        mate_limit_of_active_profile: ring_eap,
        mate_tip_clearance: ring.tip_radius - a - planet.root_radius,
        planet_tip_clearance: ring.root_radius - a - planet.tip_radius,
    }
}

/// Wraps an angle to [−half, half).
fn wrap(angle: f64, period: f64) -> f64 {
    angle - period * (angle / period + 0.5).floor()
}

/// Fraction in [0, 1).
fn frac(value: f64) -> f64 {
    let f = value - value.floor();
    if f >= 1.0 - 1e-12 { 0.0 } else { f }
}

/// Assembles the planets: orientation of each planet from the sun mesh, the ring angle from
/// planet 1, and each other planet's misfit with the ring. Also checks neighbour clearance.
pub(super) fn layout(
    cfg: &GearboxConfig,
    sun: &Gear,
    planet: &Gear,
    ring: &Gear,
    a: f64,
) -> Result<(Vec<Planet>, f64), GeometryError> {
    let (zs, zp, zr) = (sun.teeth as f64, planet.teeth as f64, ring.teeth as f64);
    let (ps, pp, pr) = (
        sun.angular_pitch(),
        planet.angular_pitch(),
        ring.angular_pitch(),
    );
    let angles: Vec<f64> = cfg.layout.planet_angles.iter().map(|a| a.si()).collect();

    // Neighbouring planets (in angular order) must clear each other's tips.
    let mut order: Vec<usize> = (0..angles.len()).collect();
    order.sort_by(|&i, &j| angles[i].total_cmp(&angles[j]));
    if angles.len() > 1 {
        for k in 0..order.len() {
            let (i, j) = (order[k], order[(k + 1) % order.len()]);
            let gap = (angles[j] - angles[i]).rem_euclid(2.0 * PI);
            let distance = 2.0 * a * (gap / 2.0).sin();
            if distance <= 2.0 * planet.tip_radius {
                let (first, second) = (i.min(j) + 1, i.max(j) + 1);
                return Err(GeometryError::PlanetCollision {
                    first,
                    second,
                    distance_mm: distance * 1e3,
                    diameter_mm: planet.tip_radius * 2e3,
                });
            }
        }
    }

    // Sun tooth 0 on the global x axis. For planet i at ψ: a sun tooth lies d_i behind the line of
    // centres; when the sun turns by d_i, that tooth sits on the line and a planet space faces the
    // sun. The planet turns −d_i·zs/zp meanwhile, so its space axis now sits at ψ + π + d_i·zs/zp.
    let mut raw = Vec::with_capacity(angles.len());
    for &psi in &angles {
        let d = wrap(psi, ps).rem_euclid(ps); // rotation of the sun until a tooth is on the line
        let planet_space_axis = psi + PI + d * zs / zp;
        let planet_tooth_axis = planet_space_axis + pp / 2.0;
        // Rotation of the planet (about its pin) until one of its teeth points at the ring (along ψ).
        let e = (psi - planet_tooth_axis).rem_euclid(pp);
        // Meanwhile the ring turns e·zp/zr (internal mesh: same sense); then a ring space faces ψ.
        let ring_space = psi - e * zp / zr;
        raw.push((psi, d, planet_tooth_axis, e, ring_space));
    }
    let ring_space_axis_angle = raw.first().map(|r| r.4).unwrap_or(0.0);
    let mut planets = Vec::with_capacity(raw.len());
    let (d1, e1) = raw.first().map(|r| (r.1, r.3)).unwrap_or((0.0, 0.0));
    for (i, &(psi, d, tooth_axis, e, ring_space)) in raw.iter().enumerate() {
        let misfit_angle = wrap(ring_space - ring_space_axis_angle, pr);
        let misfit = misfit_angle.abs() * ring.base_radius / ring_planet_cos(ring, planet, a);
        if misfit > ASSEMBLY_TOLERANCE {
            let index = (zs + zr) * psi / (2.0 * PI);
            return Err(GeometryError::Assembly {
                planet: i + 1,
                angle_deg: psi.to_degrees(),
                misfit_um: misfit * 1e6,
                tooth_index: index,
                nearest_deg: (index.round() * 2.0 * PI / (zs + zr)).to_degrees(),
            });
        }
        // Phase = time until the mesh event (a tooth axis crossing the line of centres) in
        // fractions of a mesh cycle. The sun turns forwards relative to the carrier: it waits d.
        // The planet turns backwards relative to the carrier, so its next tooth reaches ψ after
        // turning pp − e: the ring event waits on −e.
        let sun_phase = frac((d - d1) / ps);
        let ring_phase = frac((e1 - e) / pp);
        planets.push(Planet {
            index: i + 1,
            angle: psi,
            tooth_axis_angle: tooth_axis,
            sun_mesh_phase: sun_phase,
            ring_mesh_phase: ring_phase,
            ring_to_sun_phase: frac(-e / pp - d / ps),
        });
    }
    Ok((planets, ring_space_axis_angle))
}

fn ring_planet_cos(ring: &Gear, planet: &Gear, a: f64) -> f64 {
    (ring.base_radius - planet.base_radius) / a
}
