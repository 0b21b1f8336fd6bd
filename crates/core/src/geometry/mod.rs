//! Gear geometry of the planetary set: generating tools and profile shifts derived from the
//! configuration, base and pitch radii, operating centre distance, involute flanks with
//! trochoidal fillets (rack-generated sun and planets, pinion-shaper-generated ring), tooth
//! thickness, contact ratios, planet assembly and mesh phasing, and kinematics.
//!
//! Conventions: lengths in metres, angles in radians. Each gear's tooth profile is described in
//! the gear's own frame with tooth 0 centred on the +x axis; tooth k is rotated by 2πk/z in the
//! positive (input-rotation) direction. The profile shift of the ring is the shift of its
//! generating tool away from the ring axis (into the rim): a positive `x_r` widens the ring's
//! tooth spaces, a negative one thickens its teeth.
//!
//! Here: the types and [`GearSet::new`]; the gears, meshes and planet layout it builds are
//! worked out in `build`, the tooth profiles in `profile`.

mod build;
mod profile;
pub mod report;
pub mod svg;

use build::{external_gear, external_mesh, internal_mesh, layout, ring_gear};
pub use profile::{ProfilePoint, Segment, ToothProfile};

use crate::config::{ConfigError, GearboxConfig};
use serde::Serialize;
use std::f64::consts::PI;

/// Involute function inv α = tan α − α.
pub fn inv(alpha: f64) -> f64 {
    alpha.tan() - alpha
}

/// Inverse of the involute function on (0, π/2), by Newton's method from a cube-root start.
pub fn inv_inverse(value: f64) -> f64 {
    // inv α ≈ α³/3 for small α.
    let mut alpha = (3.0 * value).cbrt().min(1.4);
    for _ in 0..50 {
        let f = inv(alpha) - value;
        let df = alpha.tan().powi(2); // d(tan α − α)/dα = tan² α
        let step = f / df;
        alpha -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    alpha
}

/// How far the two meshes' base pitches may disagree (relative): the paper's modules and
/// pressure angles are given to 4 digits, which makes them agree to 1.5e-4.
pub const BASE_PITCH_TOLERANCE: f64 = 1e-3;
/// Largest circumferential misfit at the ring's pitch circle that still counts as assemblable.
pub const ASSEMBLY_TOLERANCE: f64 = 1e-6;

/// Why a gear set cannot be built from a (range-valid) configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("{gear}: {message}")]
    Gear { gear: &'static str, message: String },
    #[error(
        "planet {planet} cannot be assembled at {angle_deg:.4}°: it misfits the ring by {misfit_um:.2} µm at the pitch circle; (Zs+Zr)·angle/360° = {tooth_index:.4} must be an integer, the nearest assemblable angle is {nearest_deg:.6}°"
    )]
    Assembly {
        planet: usize,
        angle_deg: f64,
        misfit_um: f64,
        tooth_index: f64,
        nearest_deg: f64,
    },
    #[error(
        "planets {first} and {second} collide: their centres are {distance_mm:.3} mm apart, less than the planet outer diameter {diameter_mm:.3} mm"
    )]
    PlanetCollision {
        first: usize,
        second: usize,
        distance_mm: f64,
        diameter_mm: f64,
    },
}

/// Internal or external teeth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GearKind {
    External,
    Internal,
}

/// The generating rack (hob) of the external gears.
#[derive(Debug, Clone, Serialize)]
pub struct Rack {
    /// Module m0 [m].
    pub module: f64,
    /// Diametral pitch 25.4 mm / m0 [1/in].
    pub diametral_pitch: f64,
    /// Pressure angle α0 [rad].
    pub pressure_angle: f64,
    /// Cutting depth below the datum line [m].
    pub addendum: f64,
    /// Tool tip radius [m].
    pub tip_radius: f64,
}

/// The pinion shaper that generates the ring.
#[derive(Debug, Clone, Serialize)]
pub struct Shaper {
    pub teeth: usize,
    pub profile_shift: f64,
    /// Tip radius of the shaper body (outside radius) [m].
    pub outside_radius: f64,
    /// Tip rounding radius [m].
    pub tip_radius: f64,
    /// Cutting centre distance between shaper and ring [m].
    pub cutting_centre_distance: f64,
    /// Operating pressure angle of the cutting engagement [rad].
    pub cutting_pressure_angle: f64,
}

/// One gear of the set.
#[derive(Debug, Clone, Serialize)]
pub struct Gear {
    pub name: &'static str,
    pub kind: GearKind,
    pub teeth: usize,
    /// Profile shift coefficient (see the module docs for the ring's sign).
    pub profile_shift: f64,
    /// Reference (generating pitch) radius z·m0/2 [m].
    pub reference_radius: f64,
    /// Base radius [m].
    pub base_radius: f64,
    /// Tip radius: outside radius of an external gear, minor radius of the ring [m].
    pub tip_radius: f64,
    /// Root radius of the generated profile [m].
    pub root_radius: f64,
    /// Radius where the involute meets the fillet (form radius) [m].
    pub form_radius: f64,
    /// Radius of the body boundary: the bore of an external gear, the fixed outer circle of the ring [m].
    pub body_radius: f64,
    /// Root radius listed in the configuration (the drawing) [m].
    pub listed_root_radius: f64,
    /// Half angle of the tooth (external) or of the space (internal) at the base circle [rad].
    base_half_angle: f64,
    /// The sampled-on-demand profile of one tooth.
    #[serde(skip)]
    pub profile: ToothProfile,
}

impl Gear {
    /// Half angle of the tooth (external) or of the space (internal) at the base circle [rad].
    pub fn base_half_angle(&self) -> f64 {
        self.base_half_angle
    }

    /// Angular pitch 2π/z [rad].
    pub fn angular_pitch(&self) -> f64 {
        2.0 * PI / self.teeth as f64
    }

    /// Half angle of the tooth at radius `r` (angle from the tooth axis to the involute flank),
    /// for r within the involute's range; `None` outside [form radius, tip radius] range.
    pub fn involute_half_angle(&self, r: f64) -> Option<f64> {
        let (lo, hi) = match self.kind {
            GearKind::External => (self.form_radius.min(self.tip_radius), self.tip_radius),
            GearKind::Internal => (self.tip_radius, self.form_radius),
        };
        if r < lo * (1.0 - 1e-12) || r > hi * (1.0 + 1e-12) || r < self.base_radius {
            return None;
        }
        let alpha = (self.base_radius / r).min(1.0).acos();
        Some(self.half_angle_unchecked(alpha))
    }

    /// Half tooth angle at the radius whose pressure angle is `alpha` (no range check).
    fn half_angle_unchecked(&self, alpha: f64) -> f64 {
        match self.kind {
            GearKind::External => self.base_half_angle - inv(alpha),
            GearKind::Internal => PI / self.teeth as f64 - (self.base_half_angle - inv(alpha)),
        }
    }

    /// Circular tooth thickness at radius `r` [m] (arc length on the circle of radius r).
    pub fn tooth_thickness(&self, r: f64) -> Option<f64> {
        self.involute_half_angle(r).map(|psi| 2.0 * r * psi)
    }

    /// Circular tooth thickness at radius `r` on the involute extended beyond the actual flank
    /// (used for pitch-circle thickness when the pitch circle lies outside the active flank).
    pub fn involute_thickness_extended(&self, r: f64) -> f64 {
        let alpha = (self.base_radius / r).min(1.0).acos();
        2.0 * r * self.half_angle_unchecked(alpha)
    }

    /// The whole gear outline as a closed polygon in the gear's frame (tooth 0 on +x),
    /// counter-clockwise, with `points_per_segment` points on each profile segment.
    pub fn outline(&self, points_per_segment: usize) -> Vec<[f64; 2]> {
        let half = self.profile.sample(points_per_segment);
        let mut out = Vec::with_capacity(self.teeth * 2 * half.len());
        for k in 0..self.teeth {
            let axis = k as f64 * self.angular_pitch();
            for p in half.iter().rev() {
                out.push(polar(p.radius, axis - p.angle));
            }
            for p in half.iter().skip(1).take(half.len().saturating_sub(2)) {
                out.push(polar(p.radius, axis + p.angle));
            }
        }
        out
    }
}

fn polar(r: f64, angle: f64) -> [f64; 2] {
    [r * angle.cos(), r * angle.sin()]
}

/// One mesh (sun–planet or ring–planet).
#[derive(Debug, Clone, Serialize)]
pub struct Mesh {
    pub name: &'static str,
    /// Operating pressure angle at the common centre distance [rad].
    pub pressure_angle: f64,
    /// Operating pitch radius of the planet in this mesh [m].
    pub planet_pitch_radius: f64,
    /// Contact ratio (length of path of contact / base pitch).
    pub contact_ratio: f64,
    /// Length of the path of contact [m].
    pub path_of_contact: f64,
    /// Circumferential backlash at the operating pitch circle [m].
    pub backlash: f64,
    /// Planet's start of active profile (lowest contact radius on the planet) [m].
    pub planet_start_of_active_profile: f64,
    /// The mating gear's start (external) or end (internal ring) of active profile [m].
    pub mate_limit_of_active_profile: f64,
    /// Radial clearance between the mate's tip and the planet's root [m].
    pub mate_tip_clearance: f64,
    /// Radial clearance between the planet's tip and the mate's root [m].
    pub planet_tip_clearance: f64,
}

/// Position and mesh phases of one planet.
#[derive(Debug, Clone, Serialize)]
pub struct Planet {
    /// 1-based index, as in the paper.
    pub index: usize,
    /// Pin angle in the carrier frame [rad].
    pub angle: f64,
    /// Orientation of the planet's tooth 0 axis, in the global frame, at the assembled position [rad].
    pub tooth_axis_angle: f64,
    /// Phase of the sun–planet mesh in fractions of a mesh cycle, relative to planet 1.
    pub sun_mesh_phase: f64,
    /// Phase of the ring–planet mesh in fractions of a mesh cycle, relative to planet 1.
    pub ring_mesh_phase: f64,
    /// Phase of this planet's ring mesh relative to its own sun mesh (fraction of a cycle).
    pub ring_to_sun_phase: f64,
}

/// Kinematics at a given input speed, ring fixed, sun input, carrier output.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Kinematics {
    /// Sun (input) speed [rad/s].
    pub sun_speed: f64,
    /// Carrier (output) speed [rad/s].
    pub carrier_speed: f64,
    /// Planet speed about its own axis relative to the carrier [rad/s] (negative: opposite to the sun).
    pub planet_speed_relative: f64,
    /// Absolute planet speed [rad/s].
    pub planet_speed: f64,
    /// Speed ratio sun / carrier.
    pub ratio: f64,
    /// Tooth-mesh frequency [Hz].
    pub mesh_frequency: f64,
    /// Time of one carrier revolution [s].
    pub carrier_period: f64,
}

/// The derived geometry of a planetary set.
#[derive(Debug, Clone, Serialize)]
pub struct GearSet {
    pub rack: Rack,
    pub shaper: Shaper,
    /// Common base module m·cos α [m].
    pub base_module: f64,
    /// Base pitch π·m_b [m].
    pub base_pitch: f64,
    /// Operating centre distance sun–planet = ring–planet [m].
    pub centre_distance: f64,
    pub face_width: f64,
    pub sun: Gear,
    pub planet: Gear,
    pub ring: Gear,
    pub sun_planet: Mesh,
    pub ring_planet: Mesh,
    pub planets: Vec<Planet>,
    /// Angle of a ring space axis at assembly, global frame [rad].
    pub ring_space_axis_angle: f64,
    /// Kinematics at the configuration's operating point.
    pub kinematics: Kinematics,
}

impl GearSet {
    /// Derives the whole geometry from a validated configuration.
    pub fn new(cfg: &GearboxConfig) -> Result<GearSet, GeometryError> {
        let g = &cfg.gears;
        let zs = g.sun.teeth as f64;
        let zp = g.planet.teeth as f64;
        let zr = g.ring.teeth as f64;
        let sp = &cfg.meshes.sun_planet;
        let rp = &cfg.meshes.ring_planet;

        // 1. Common base module from both meshes' operating data.
        let mb_sp = sp.operating_module.si() * sp.operating_pressure_angle.si().cos();
        let mb_rp = rp.operating_module.si() * rp.operating_pressure_angle.si().cos();
        let mismatch = (mb_sp - mb_rp).abs() / mb_sp.max(mb_rp);
        if mismatch > BASE_PITCH_TOLERANCE {
            return Err(ConfigError::Inconsistent {
                field: "meshes.ring_planet.operating_pressure_angle".into(),
                message: format!(
                    "the meshes have different base pitches: π·m·cos α = {:.5} mm (sun–planet) and {:.5} mm (ring–planet) differ by {:.3}%, valid range is at most {}%",
                    PI * mb_sp * 1e3,
                    PI * mb_rp * 1e3,
                    mismatch * 100.0,
                    BASE_PITCH_TOLERANCE * 100.0
                ),
            }
            .into());
        }
        let mb = 0.5 * (mb_sp + mb_rp);

        // 2. Generating rack: its module follows from the base module and its pressure angle.
        let rc = &cfg.cutters.rack;
        let alpha0 = rc.pressure_angle.si();
        let m0 = mb / alpha0.cos();
        let rack = Rack {
            module: m0,
            diametral_pitch: 0.0254 / m0,
            pressure_angle: alpha0,
            addendum: rc.addendum_coefficient * m0,
            tip_radius: rc.tip_radius_coefficient * m0,
        };

        // 3. Base radii and a common operating centre distance.
        let (rbs, rbp, rbr) = (zs * mb / 2.0, zp * mb / 2.0, zr * mb / 2.0);
        let a_sp = (rbs + rbp) / sp.operating_pressure_angle.si().cos();
        let a_rp = (rbr - rbp) / rp.operating_pressure_angle.si().cos();
        let a = 0.5 * (a_sp + a_rp);
        let alpha_sp = ((rbs + rbp) / a).acos();
        let alpha_rp = ((rbr - rbp) / a).acos();

        // 4. Profile shifts. The backlash condition fixes x_s + x_p (and x_r − x_p); the
        //    difference of the listed root diameters (cut by the same rack) fixes x_s − x_p.
        let t0 = alpha0.tan();
        let sum_sp = ((zs + zp) * (inv(alpha_sp) - inv(alpha0))
            - sp.backlash.si() / (a * 2.0 / (zs + zp)))
            / (2.0 * t0);
        let diff_sp = ((g.sun.root_diameter.si() - zs * m0)
            - (g.planet.root_diameter.si() - zp * m0))
            / (2.0 * m0);
        let xs = 0.5 * (sum_sp + diff_sp);
        let xp = 0.5 * (sum_sp - diff_sp);
        let xr = xp
            + ((zr - zp) * (inv(alpha_rp) - inv(alpha0))
                + rp.backlash.si() / (a * 2.0 / (zr - zp)))
                / (2.0 * t0);

        // 5. Gears with their generated profiles.
        let sun = external_gear("sun", &g.sun, xs, mb, &rack)?;
        let planet = external_gear("planet", &g.planet, xp, mb, &rack)?;
        let (ring, shaper) = ring_gear(cfg, xr, mb, &rack)?;

        // 6. Meshes.
        let sun_planet = external_mesh(&sun, &planet, a, alpha_sp, sp.backlash.si(), mb);
        let ring_planet = internal_mesh(&ring, &planet, a, alpha_rp, rp.backlash.si(), mb);
        for (mesh, mate) in [(&sun_planet, &sun), (&ring_planet, &ring)] {
            if mesh.mate_tip_clearance <= 0.0 || mesh.planet_tip_clearance <= 0.0 {
                return Err(GeometryError::Gear {
                    gear: mate.name,
                    message: format!(
                        "{} mesh: a tip reaches the mating root (tip clearances {:.4} mm and {:.4} mm must be positive)",
                        mesh.name,
                        mesh.mate_tip_clearance * 1e3,
                        mesh.planet_tip_clearance * 1e3
                    ),
                });
            }
            if mesh.contact_ratio < 1.0 {
                return Err(GeometryError::Gear {
                    gear: mate.name,
                    message: format!(
                        "{} mesh: contact ratio {:.3} is below 1",
                        mesh.name, mesh.contact_ratio
                    ),
                });
            }
        }

        // 7. Planet layout: assembly, clearance between neighbours, orientations and phases.
        let (planets, ring_space_axis_angle) = layout(cfg, &sun, &planet, &ring, a)?;

        let kinematics = kinematics(
            g.sun.teeth as usize,
            g.ring.teeth as usize,
            g.planet.teeth as usize,
            cfg.operating_point.input_speed.si(),
        );
        Ok(GearSet {
            rack,
            shaper,
            base_module: mb,
            base_pitch: PI * mb,
            centre_distance: a,
            face_width: g.face_width.si(),
            sun,
            planet,
            ring,
            sun_planet,
            ring_planet,
            planets,
            ring_space_axis_angle,
            kinematics,
        })
    }

    /// Kinematics at another input speed.
    pub fn kinematics_at(&self, sun_speed: f64) -> Kinematics {
        kinematics(
            self.sun.teeth,
            self.ring.teeth,
            self.planet.teeth,
            sun_speed,
        )
    }
}

/// Kinematics of a planetary with fixed ring, sun input and carrier output.
pub fn kinematics(zs: usize, zr: usize, zp: usize, sun_speed: f64) -> Kinematics {
    let (zs, zr, zp) = (zs as f64, zr as f64, zp as f64);
    let carrier_speed = sun_speed * zs / (zs + zr);
    let planet_speed_relative = -(sun_speed - carrier_speed) * zs / zp;
    Kinematics {
        sun_speed,
        carrier_speed,
        planet_speed_relative,
        planet_speed: carrier_speed + planet_speed_relative,
        ratio: (zs + zr) / zs,
        mesh_frequency: zr * carrier_speed / (2.0 * PI),
        carrier_period: if carrier_speed > 0.0 {
            2.0 * PI / carrier_speed
        } else {
            f64::INFINITY
        },
    }
}
