//! Derived quantities of the tables and their ISO 6336 references: single-pair stiffness at
//! the pitch point, mean mesh stiffness over a mesh cycle, the sun's worst single-pair fillet
//! stress, and the pitch-point contact half-width. Used by `gearbox-twin fe` and the tests;
//! the command's summary table is in `summary`.

use super::element::PlaneMaterial;
use super::halfplane;
use super::iso6336;
use super::tables::{Flank, FlankPoint, GearTables, LoadSpread, Tables};
use crate::config::GearboxConfig;
use crate::geometry::GearSet;
use serde::Serialize;

mod summary;

pub use summary::{GearStats, Summary, summary, table};

/// The two meshes of the set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshId {
    SunPlanet,
    RingPlanet,
}

/// One mesh's geometry along its line of action (roll lengths of the mate, i.e. sun or ring,
/// and of the planet at the start of the path; both measured from their base tangent points).
#[derive(Debug, Clone, Copy)]
struct LineOfAction {
    internal: bool,
    /// a·sin α_w [m].
    line: f64,
    /// Mate roll at the start of the path [m] and path length [m].
    mate_start: f64,
    path: f64,
    base_pitch: f64,
}

impl LineOfAction {
    fn new(set: &GearSet, id: MeshId) -> LineOfAction {
        let roll = |r: f64, rb: f64| (r * r - rb * rb).max(0.0).sqrt();
        let (mate, mesh) = match id {
            MeshId::SunPlanet => (&set.sun, &set.sun_planet),
            MeshId::RingPlanet => (&set.ring, &set.ring_planet),
        };
        let line = set.centre_distance * mesh.pressure_angle.sin();
        let lp = roll(set.planet.tip_radius, set.planet.base_radius);
        let lm = roll(mate.tip_radius, mate.base_radius);
        let internal = id == MeshId::RingPlanet;
        // External: ρ_s + ρ_p = line, path starts where the planet tip meets the sun flank.
        // Internal: ρ_r − ρ_p = line, path starts at the ring's tip (smallest ring roll).
        let mate_start = if internal { lm } else { line - lp };
        LineOfAction {
            internal,
            line,
            mate_start,
            path: mesh.path_of_contact,
            base_pitch: set.base_pitch,
        }
    }
    /// (mate roll, planet roll) at path coordinate s.
    fn rolls(&self, s: f64) -> (f64, f64) {
        let m = self.mate_start + s;
        if self.internal {
            (m, m - self.line)
        } else {
            (m, self.line - m)
        }
    }
    fn pitch_s(&self, mate_pitch_roll: f64) -> f64 {
        mate_pitch_roll - self.mate_start
    }
}

/// The operating normal force per planet mesh [N].
pub fn operating_force(cfg: &GearboxConfig, set: &GearSet) -> f64 {
    cfg.operating_point.input_torque.si() / (set.planets.len().max(1) as f64 * set.sun.base_radius)
}

/// Relative radius of curvature at (mate roll, planet roll) [m].
fn relative_radius(internal: bool, mate_roll: f64, planet_roll: f64) -> f64 {
    // The ring flank is concave: 1/R = 1/ρ_p − 1/ρ_r.
    if internal {
        1.0 / (1.0 / planet_roll - 1.0 / mate_roll)
    } else {
        1.0 / (1.0 / planet_roll + 1.0 / mate_roll)
    }
}

/// Stiffness comparison of one mesh.
#[derive(Debug, Clone, Serialize)]
pub struct MeshStiffness {
    pub mesh: MeshId,
    /// Normal force per mesh used for the Hertz term [N] and its line load [N/mm].
    pub force: f64,
    pub line_load_n_per_mm: f64,
    /// Hertz half-width at the pitch point [m].
    pub half_width: f64,
    /// Compliance of mate and planet tooth at the pitch point [m/N] (incl. near field).
    pub mate_compliance: f64,
    pub planet_compliance: f64,
    /// FE single-pair stiffness at the pitch point [N/(mm·µm)].
    pub fe_single: f64,
    /// ISO c'_th, C_B and c'_th·C_B [N/(mm·µm)].
    pub iso_c_th: f64,
    pub iso_c_b: f64,
    pub iso_single: f64,
    /// ISO's c' = c'_th·C_M·C_R·C_B with C_M = 0.8, C_R = 1 (solid blank) [N/(mm·µm)]: the
    /// standard's practical value (C_M covers real-world blank effects a 2D FE leaves out),
    /// shown beside the theoretical one.
    pub iso_c_m: f64,
    pub iso_single_cm: f64,
    /// FE mean mesh stiffness over a mesh cycle and ISO c_γα (with c' = c'_th·C_B) [N/(mm·µm)].
    pub fe_mean: f64,
    pub iso_mean: f64,
    /// ISO c_γα with c' = c'_th·C_M·C_B, C_M = 0.8 [N/(mm·µm)].
    pub iso_mean_cm: f64,
    pub contact_ratio: f64,
}

fn pt(roll: f64) -> FlankPoint {
    FlankPoint {
        flank: Flank::Positive,
        roll,
    }
}

/// Mesh stiffness of the pairs in contact at path coordinate `s` [N/m], solving the load
/// sharing with the coupled compliance matrix W (W λ = δ 1, k = 1ᵀ W⁻¹ 1).
fn mesh_stiffness_at(
    mate: &GearTables,
    planet: &GearTables,
    loa: &LineOfAction,
    s: f64,
    force: f64,
    e_star: f64,
) -> f64 {
    let mut pairs: Vec<(f64, f64)> = Vec::with_capacity(4);
    // Pairs one base pitch apart along the line of action.
    let mut s0 = s.rem_euclid(loa.base_pitch);
    while s0 <= loa.path + 1e-12 {
        pairs.push(loa.rolls(s0));
        s0 += loa.base_pitch;
    }
    let n = pairs.len();
    if n == 0 {
        return 0.0;
    }
    let mut w = nalgebra::DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        let (mi, pi) = pairs[i];
        let a = halfplane::hertz_half_width(
            force / n as f64 / mate.face_width,
            relative_radius(loa.internal, mi, pi),
            e_star,
        );
        for j in 0..n {
            let (mj, pj) = pairs[j];
            let k = j as i64 - i as i64;
            // The mate tooth further along the path is the next one in its rotation (+1);
            // the planet's is the previous one (−1). The neighbour coupling is nearly symmetric.
            w[(j, i)] =
                mate.flank_compliance(pt(mi), pt(mj), k, LoadSpread::Hertz { half_width: a })
                    + planet.flank_compliance(
                        pt(pi),
                        pt(pj),
                        -k,
                        LoadSpread::Hertz { half_width: a },
                    );
        }
    }
    let ones = nalgebra::DVector::<f64>::from_element(n, 1.0);
    match w.lu().solve(&ones) {
        Some(l) => l.sum(),
        None => 0.0,
    }
}

/// Pitch-point and mean mesh stiffness of one mesh against ISO 6336-1.
pub fn mesh_stiffness(
    cfg: &GearboxConfig,
    set: &GearSet,
    tables: &Tables,
    id: MeshId,
) -> MeshStiffness {
    let material = super::tables::plane_material(cfg);
    let e_star = halfplane::contact_modulus(&material, &material);
    let loa = LineOfAction::new(set, id);
    let (mate, mate_gear, mesh) = match id {
        MeshId::SunPlanet => (&tables.sun, &set.sun, &set.sun_planet),
        MeshId::RingPlanet => (&tables.ring, &set.ring, &set.ring_planet),
    };
    let planet = &tables.planet;
    let force = operating_force(cfg, set);
    let w = force / set.face_width;
    let mate_pitch = mate_gear.base_radius * mesh.pressure_angle.tan();
    let (mr, pr) = loa.rolls(loa.pitch_s(mate_pitch));
    let a = halfplane::hertz_half_width(w, relative_radius(loa.internal, mr, pr), e_star);
    let cm = mate.flank_compliance(pt(mr), pt(mr), 0, LoadSpread::Hertz { half_width: a });
    let cp = planet.flank_compliance(pt(pr), pt(pr), 0, LoadSpread::Hertz { half_width: a });
    // Stiffness per unit face width: 1/((c_m + c_p)·b) [N/m²] → N/(mm·µm).
    let fe_single = 1.0 / ((cm + cp) * set.face_width) / iso6336::STIFFNESS_UNIT;
    let zn2 = if loa.internal {
        f64::INFINITY
    } else {
        set.sun.teeth as f64
    };
    // ISO's pinion is the smaller gear: the sun for sun–planet, the planet for ring–planet.
    let (zn1, x1, zn2, x2) = match id {
        MeshId::SunPlanet => (
            zn2,
            set.sun.profile_shift,
            set.planet.teeth as f64,
            set.planet.profile_shift,
        ),
        MeshId::RingPlanet => (
            set.planet.teeth as f64,
            set.planet.profile_shift,
            zn2,
            set.ring.profile_shift,
        ),
    };
    let iso_c_th = 1.0 / iso6336::q_prime(zn1, zn2, x1, x2);
    let iso_c_b = iso6336::basic_rack_factor(
        cfg.cutters.rack.addendum_coefficient,
        cfg.cutters.rack.pressure_angle.si(),
    );
    let iso_single = iso_c_th * iso_c_b;
    let iso_c_m = 0.8;
    let samples = 48;
    let mean_k: f64 = (0..samples)
        .map(|i| {
            mesh_stiffness_at(
                mate,
                planet,
                &loa,
                loa.base_pitch * (i as f64 + 0.5) / samples as f64,
                force,
                e_star,
            )
        })
        .sum::<f64>()
        / samples as f64;
    MeshStiffness {
        mesh: id,
        force,
        line_load_n_per_mm: w * 1e-3,
        half_width: a,
        mate_compliance: cm,
        planet_compliance: cp,
        fe_single,
        iso_c_th,
        iso_c_b,
        iso_single,
        iso_c_m,
        iso_single_cm: iso_c_m * iso_single,
        fe_mean: mean_k / set.face_width / iso6336::STIFFNESS_UNIT,
        iso_mean: iso6336::mean_mesh_stiffness(iso_single, mesh.contact_ratio),
        iso_mean_cm: iso6336::mean_mesh_stiffness(iso_c_m * iso_single, mesh.contact_ratio),
        contact_ratio: mesh.contact_ratio,
    }
}

/// The sun's fillet stress at its worst single-pair load position against ISO 6336-3.
#[derive(Debug, Clone, Serialize)]
pub struct RootStress {
    /// Normal force on the single pair [N].
    pub force: f64,
    /// Roll length of the worst load position on the sun [m] and its radius [m].
    pub worst_roll: f64,
    pub worst_radius: f64,
    /// Largest tensile fillet stress [Pa] and where (fillet parameter t).
    pub fe_stress: f64,
    pub fe_fillet_t: f64,
    /// ISO σ_F0 [Pa] with Y_B = 1: the acceptance reference (issue 15, decision 2). The paper's
    /// sun bore is a rigid circle that clamps the rim, and the FE root stress barely moves with
    /// rim thickness (359.8 MPa at s_R 15.3 mm, 358.6 MPa at 6.7 mm), so ISO's thin-rim factor
    /// does not apply to this model.
    pub iso_stress: f64,
    /// ISO σ_F0 [Pa] with the rim thickness factor Y_B of the sun's s_R (`iso.y_b`): what a
    /// thin-rimmed sun on a compliant hub would see; reported, not the acceptance.
    pub iso_stress_thin_rim: f64,
    /// ISO factors; `y_b` is the thin-rim factor of the sun's s_R/h_t.
    pub iso: iso6336::RootStressFactors,
}

/// Largest tensile stress on the loaded-side fillet of the loaded tooth for a load at `roll`
/// [Pa/N] and the fillet parameter where it occurs.
pub fn max_fillet_stress(t: &GearTables, roll: f64) -> (f64, f64) {
    let mut best = (f64::NEG_INFINITY, 0.0);
    for m in 0..t.fillet_t.len() {
        let s = t.fillet_stress(pt(roll), 0, Flank::Positive, m);
        if s > best.0 {
            best = (s, t.fillet_t[m]);
        }
    }
    best
}

/// Sun root stress over its single-pair zone of the sun–planet mesh.
pub fn sun_root_stress(cfg: &GearboxConfig, set: &GearSet, tables: &Tables) -> RootStress {
    let loa = LineOfAction::new(set, MeshId::SunPlanet);
    let force = operating_force(cfg, set);
    let (lo, hi) = (loa.path - loa.base_pitch, loa.base_pitch);
    let mut worst = (f64::NEG_INFINITY, 0.0, 0.0);
    let n = 40;
    for i in 0..=n {
        let s = lo + (hi - lo) * i as f64 / n as f64;
        let (roll, _) = loa.rolls(s);
        let (sigma, t) = max_fillet_stress(&tables.sun, roll);
        if sigma > worst.0 {
            worst = (sigma, t, roll);
        }
    }
    let rack = &set.rack;
    let input = iso6336::RootStressInput {
        teeth: set.sun.teeth as f64,
        module: rack.module,
        pressure_angle: rack.pressure_angle,
        profile_shift: set.sun.profile_shift,
        rack_dedendum: rack.addendum,
        rack_tip_radius: rack.tip_radius,
        tip_diameter: 2.0 * set.sun.tip_radius,
        contact_ratio: set.sun_planet.contact_ratio,
        root_diameter: 2.0 * set.sun.root_radius,
        rim_thickness: set.sun.root_radius - set.sun.body_radius,
    };
    let iso = iso6336::root_stress_factors(&input);
    // F_t at the reference circle = F_n cos α_n (transverse, spur).
    let ft = force * rack.pressure_angle.cos() / set.face_width;
    let iso_rigid_bore = iso6336::RootStressFactors { y_b: 1.0, ..iso };
    RootStress {
        force,
        worst_roll: worst.2,
        worst_radius: tables.sun.radius_at_roll(worst.2),
        fe_stress: worst.0 * force,
        fe_fillet_t: worst.1,
        iso_stress: iso6336::root_stress(ft, rack.module, &iso_rigid_bore),
        iso_stress_thin_rim: iso6336::root_stress(ft, rack.module, &iso),
        iso,
    }
}

/// Contact half-width from a discretised contact of the two flanks at the pitch point.
#[derive(Debug, Clone, Serialize)]
pub struct HalfWidth {
    pub mesh: MeshId,
    /// Hertz half-width [m] and the discretised solution's [m].
    pub hertz: f64,
    pub computed: f64,
}

/// Solves the pitch-point contact of `id` on strips of uniform pressure: the elastic part of
/// each body is the half-plane strip solution (the near field the tables use) plus the tables'
/// structural compliance; the separation is x²/(2R). Projected Gauss–Seidel on the pressures,
/// total force fixed; the half-width is where the pressure ends (linear extrapolation).
pub fn pitch_half_width(
    cfg: &GearboxConfig,
    set: &GearSet,
    tables: &Tables,
    id: MeshId,
) -> HalfWidth {
    let material: PlaneMaterial = super::tables::plane_material(cfg);
    let e_star = halfplane::contact_modulus(&material, &material);
    let loa = LineOfAction::new(set, id);
    let (mate, mate_gear, mesh) = match id {
        MeshId::SunPlanet => (&tables.sun, &set.sun, &set.sun_planet),
        MeshId::RingPlanet => (&tables.ring, &set.ring, &set.ring_planet),
    };
    let w = operating_force(cfg, set) / set.face_width;
    let (mr, pr) = loa.rolls(loa.pitch_s(mate_gear.base_radius * mesh.pressure_angle.tan()));
    let r = relative_radius(loa.internal, mr, pr);
    let hertz = halfplane::hertz_half_width(w, r, e_star);
    let n = 160;
    let span = 1.6 * hertz;
    let dx = 2.0 * span / n as f64;
    let x: Vec<f64> = (0..n).map(|i| -span + dx * (i as f64 + 0.5)).collect();
    // Influence of strip j's unit pressure on point i (both bodies), per unit thickness.
    let mut c = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            let hp =
                2.0 * halfplane::strip_surface_displacement(&material, 1.0, dx / 2.0, x[i] - x[j]);
            // Structural part (smooth over the band): roll offsets along the flanks.
            let st = (mate.structural_compliance(pt(mr + x[j]), pt(mr + x[i]), 0)
                + planet_struct(tables, pr, x[i], x[j], loa.internal))
                * mate.face_width
                * dx;
            c[i * n + j] = hp + st;
        }
    }
    let gap: Vec<f64> = x.iter().map(|xi| xi * xi / (2.0 * r)).collect();
    // Unknowns p ≥ 0 and approach δ: Σ_j c_ij p_j = δ − g_i on the contact set A, p = 0
    // outside, Σ p_j dx = w. Active-set iteration: drop strips in tension, add penetrating ones.
    let mut active: Vec<bool> = gap.iter().map(|g| *g < hertz * hertz / (2.0 * r)).collect();
    let mut p = vec![0.0; n];
    for _ in 0..100 {
        let idx: Vec<usize> = (0..n).filter(|&i| active[i]).collect();
        let m = idx.len();
        let mut a = nalgebra::DMatrix::<f64>::zeros(m + 1, m + 1);
        let mut rhs = nalgebra::DVector::<f64>::zeros(m + 1);
        for (ri, &i) in idx.iter().enumerate() {
            for (rj, &j) in idx.iter().enumerate() {
                a[(ri, rj)] = c[i * n + j];
            }
            a[(ri, m)] = -1.0;
            rhs[ri] = -gap[i];
            a[(m, ri)] = dx;
        }
        rhs[m] = w;
        let Some(sol) = a.lu().solve(&rhs) else { break };
        p.fill(0.0);
        for (ri, &i) in idx.iter().enumerate() {
            p[i] = sol[ri];
        }
        let delta = sol[m];
        let mut changed = false;
        for i in 0..n {
            if active[i] && p[i] < 0.0 {
                active[i] = false;
                changed = true;
            } else if !active[i] {
                let u: f64 = (0..n).map(|j| c[i * n + j] * p[j]).sum();
                if u + gap[i] < delta {
                    active[i] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    for v in &mut p {
        *v = v.max(0.0);
    }
    // Half-width: outermost loaded strips, extrapolating p² linearly (p ∝ √(a² − x²)).
    let edge = |range: &mut dyn Iterator<Item = usize>| -> f64 {
        let idx: Vec<usize> = range.filter(|&i| p[i] > 0.0).take(2).collect();
        if idx.len() < 2 {
            return f64::NAN;
        }
        let (i0, i1) = (idx[0], idx[1]);
        let (q0, q1) = (p[i0] * p[i0], p[i1] * p[i1]);
        // p² is linear in x² near the edge: find x² where p² = 0.
        let (a0, a1) = (x[i0] * x[i0], x[i1] * x[i1]);
        (a0 + (a0 - a1) * q0 / (q1 - q0)).max(0.0).sqrt()
    };
    let right = edge(&mut (0..n).rev());
    let left = edge(&mut (0..n));
    HalfWidth {
        mesh: id,
        hertz,
        computed: 0.5 * (left + right),
    }
}

fn planet_struct(tables: &Tables, pr: f64, xi: f64, xj: f64, internal: bool) -> f64 {
    // The planet's roll runs the other way along the common tangent for an external mesh.
    let s = if internal { 1.0 } else { -1.0 };
    tables
        .planet
        .structural_compliance(pt(pr + s * xj), pt(pr + s * xi), 0)
}
