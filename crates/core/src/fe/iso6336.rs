//! ISO 6336 reference values used to validate the FE tables (reference/formulas.md).
//!
//! - Part 1: theoretical single stiffness c'_th from the polynomial q', the basic-rack factor
//!   C_B, and the mean mesh stiffness c_γα = c'(0.75 ε_α + 0.25).
//! - Part 3, method B: tooth form factor Y_F and stress correction factor Y_S for a
//!   rack-generated external gear (30° tangent at the critical section, load at the outer point
//!   of single pair tooth contact), the rim thickness factor Y_B, and σ_F0.
//!
//! Internal gears: part 1's q' is evaluated with z_n2 → ∞ (ISO 6336-1 §9 says to use
//! z_n2 = ∞ for internal gears in the formula; the x2 terms are small either way).

use std::f64::consts::PI;

/// q' coefficients C1..C9 [mm·µm/N].
const C: [f64; 9] = [
    0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182,
];

/// Minimum flexibility q' [mm·µm/N] of a spur pair with virtual tooth numbers `zn1`, `zn2`
/// (`f64::INFINITY` for an internal mate) and profile shifts `x1`, `x2`.
pub fn q_prime(zn1: f64, zn2: f64, x1: f64, x2: f64) -> f64 {
    let inv2 = if zn2.is_finite() { 1.0 / zn2 } else { 0.0 };
    C[0] + C[1] / zn1
        + C[2] * inv2
        + C[3] * x1
        + C[4] * x1 / zn1
        + C[5] * x2
        + C[6] * x2 * inv2
        + C[7] * x1 * x1
        + C[8] * x2 * x2
}

/// Basic-rack factor C_B = [1 + 0.5(1.2 − h_fP/m_n)]·[1 − 0.02(20° − α_Pn)], α in degrees.
pub fn basic_rack_factor(dedendum_over_module: f64, rack_pressure_angle: f64) -> f64 {
    (1.0 + 0.5 * (1.2 - dedendum_over_module))
        * (1.0 - 0.02 * (20.0 - rack_pressure_angle.to_degrees()))
}

/// Converts N/(mm·µm) to N/m per metre of face width (the 2D FE's unit): 1 N/(mm·µm) = 1e9 N/m².
pub const STIFFNESS_UNIT: f64 = 1e9;

/// Mean mesh stiffness c_γα = c'(0.75 ε_α + 0.25) (same unit as `single`).
pub fn mean_mesh_stiffness(single: f64, contact_ratio: f64) -> f64 {
    single * (0.75 * contact_ratio + 0.25)
}

/// Inputs of ISO 6336-3 method B for a rack-generated external spur gear.
#[derive(Debug, Clone, Copy)]
pub struct RootStressInput {
    /// Number of teeth.
    pub teeth: f64,
    /// Normal module of the generating rack m_n [m].
    pub module: f64,
    /// Rack pressure angle α_n [rad].
    pub pressure_angle: f64,
    /// Profile shift coefficient x.
    pub profile_shift: f64,
    /// Rack dedendum h_fP (the tool's addendum) [m].
    pub rack_dedendum: f64,
    /// Rack tip radius ρ_fP [m].
    pub rack_tip_radius: f64,
    /// Tip diameter d_a [m].
    pub tip_diameter: f64,
    /// Transverse contact ratio ε_α of the mesh.
    pub contact_ratio: f64,
    /// Root diameter d_f [m] and rim thickness s_R [m] below the root, for Y_B.
    pub root_diameter: f64,
    pub rim_thickness: f64,
}

/// Results of method B.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct RootStressFactors {
    pub y_f: f64,
    pub y_s: f64,
    pub y_b: f64,
    /// Critical section thickness s_Fn [m], bending arm h_Fe [m], fillet radius ρ_F [m].
    pub s_fn: f64,
    pub h_fe: f64,
    pub rho_f: f64,
    /// Diameter of the outer point of single pair contact d_en [m].
    pub d_en: f64,
}

/// ISO 6336-3 method B factors (Y_β = Y_DT = 1 for a spur gear with ε_α < 2).
pub fn root_stress_factors(g: &RootStressInput) -> RootStressFactors {
    let (z, m, an, x) = (g.teeth, g.module, g.pressure_angle, g.profile_shift);
    let (hfp, rfp) = (g.rack_dedendum, g.rack_tip_radius);
    let e = PI / 4.0 * m - hfp * an.tan() - (1.0 - an.sin()) * rfp / an.cos(); // s_pr = 0
    let gg = rfp / m - hfp / m + x;
    let h = 2.0 / z * (PI / 2.0 - e / m) - PI / 3.0;
    let mut theta = PI / 6.0;
    for _ in 0..100 {
        theta = 2.0 * gg / z * theta.tan() - h;
    }
    let s_fn = m * (z * (PI / 3.0 - theta).sin() + 3f64.sqrt() * (gg / theta.cos() - rfp / m));
    let rho_f =
        m * (rfp / m + 2.0 * gg * gg / (theta.cos() * (z * theta.cos().powi(2) - 2.0 * gg)));
    let d = z * m;
    let db = d * an.cos();
    let pb = PI * m * an.cos();
    let ra = g.tip_diameter / 2.0;
    let roll_en = ((ra * ra - (db / 2.0).powi(2)).sqrt() - pb * (g.contact_ratio - 1.0)).max(0.0);
    let d_en = 2.0 * (roll_en * roll_en + (db / 2.0).powi(2)).sqrt();
    let alpha_en = (db / d_en).acos();
    let inv = |a: f64| a.tan() - a;
    let gamma_e = (PI / 2.0 + 2.0 * x * an.tan()) / z + inv(an) - inv(alpha_en);
    let alpha_fen = alpha_en - gamma_e;
    let h_fe = m
        * 0.5
        * ((gamma_e.cos() - gamma_e.sin() * alpha_fen.tan()) * d_en / m
            - z * (PI / 3.0 - theta).cos()
            - gg / theta.cos()
            + rfp / m);
    let y_f = (6.0 * h_fe / m * alpha_fen.cos()) / ((s_fn / m).powi(2) * an.cos());
    let l = s_fn / h_fe;
    let q_s = s_fn / (2.0 * rho_f);
    let y_s = (1.2 + 0.13 * l) * q_s.powf(1.0 / (1.21 + 2.3 / l));
    let h_t = (g.tip_diameter - g.root_diameter) / 2.0;
    let ratio = g.rim_thickness / h_t;
    let y_b = if ratio >= 1.2 {
        1.0
    } else {
        1.6 * (2.242 * h_t / g.rim_thickness).ln()
    };
    RootStressFactors {
        y_f,
        y_s,
        y_b,
        s_fn,
        h_fe,
        rho_f,
        d_en,
    }
}

/// Nominal tooth root stress σ_F0 = F_t/(b m_n) Y_F Y_S Y_B [Pa] for a tangential force per
/// unit face width `ft_per_width` [N/m] (F_t at the reference circle).
pub fn root_stress(ft_per_width: f64, module: f64, f: &RootStressFactors) -> f64 {
    ft_per_width / module * f.y_f * f.y_s * f.y_b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formulas.md check case (KISSsoft-verified): m_n 8, z 17/103, x 0.145/0, β 15.8°:
    /// c'_th = 17.86 N/(mm·µm). Virtual teeth z_n = z/(cos²β_b cos β).
    #[test]
    fn q_prime_reproduces_the_public_check_case() {
        let beta = 15.8f64.to_radians();
        let an = 20f64.to_radians();
        let at = (an.tan() / beta.cos()).atan();
        let beta_b = (beta.tan() * at.cos()).atan();
        let zn = |z: f64| z / (beta_b.cos().powi(2) * beta.cos());
        let c_th = 1.0 / q_prime(zn(17.0), zn(103.0), 0.145, 0.0);
        assert!((c_th - 17.86).abs() < 0.05, "c'_th = {c_th}");
    }
}
