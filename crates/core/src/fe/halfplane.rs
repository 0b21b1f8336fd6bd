//! Closed-form half-plane solutions for the near-contact part of the flank compliance
//! (reference/formulas.md): Flamant's line load, the Weber–Banaschek approach under a Hertz
//! line contact, and Hertz's half-width. All per unit thickness; `w` is a line load [N/m].

use super::element::PlaneMaterial;
use std::f64::consts::PI;

/// Normal displacement (into the material, positive) of the half-plane at surface offset `x`
/// and depth `z` under a normal line load `w` at the origin, up to the additive constant of 2D
/// elasticity (the reference is r = 1 m) [m]. Flamant: u_z = w/(4πG)[−(κ+1) ln r − 2x²/r²].
pub fn flamant_normal(material: &PlaneMaterial, w: f64, x: f64, z: f64) -> f64 {
    let g = material.shear_modulus();
    let k = material.kolosov();
    let r2 = x * x + z * z;
    w / (4.0 * PI * g) * (-(k + 1.0) * 0.5 * r2.ln() - 2.0 * x * x / r2)
}

/// Relative approach of the surface point at offset `x` and the point at depth `h` below it
/// (Flamant, point load at the origin), [m]: u(x, 0) − u(x, h). Valid for |x| ≫ the contact
/// half-width; the load point itself needs [`weber_approach`].
pub fn flamant_approach(material: &PlaneMaterial, w: f64, x: f64, h: f64) -> f64 {
    flamant_normal(material, w, x, 0.0) - flamant_normal(material, w, x, h)
}

/// Weber–Banaschek: approach of the surface under a Hertz line contact of half-width `a` to
/// the point at depth `h` on the load line [m]:
/// δ = 2w/(π E') · [ln(2h/a) − ν'/(2(1 − ν'))], E' = E/(1−ν²), ν' = ν (plane strain);
/// in plane stress E' = E and ν' = ν/(1+ν) (the plane-stress equivalent Poisson ratio).
pub fn weber_approach(material: &PlaneMaterial, w: f64, a: f64, h: f64) -> f64 {
    Weber::new(material, w, h).approach(a)
}

/// [`weber_approach`] of one material, line load and depth, its constants worked out once
/// (the model reads it for every contact pair of every solve): the same figure to the bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weber {
    /// 2w/(π E').
    scale: f64,
    /// 2h.
    two_h: f64,
    /// ν'/(2(1 − ν')).
    poisson_term: f64,
}

impl Weber {
    pub fn new(material: &PlaneMaterial, w: f64, h: f64) -> Weber {
        let nu = match material.plane {
            super::Plane::Strain => material.poissons_ratio,
            super::Plane::Stress => material.poissons_ratio / (1.0 + material.poissons_ratio),
        };
        Weber {
            scale: 2.0 * w / (PI * material.effective_modulus()),
            two_h: 2.0 * h,
            poisson_term: nu / (2.0 * (1.0 - nu)),
        }
    }

    /// The approach [m] under a Hertz strip of half-width `a` [m].
    pub fn approach(&self, a: f64) -> f64 {
        self.scale * ((self.two_h / a).ln() - self.poisson_term)
    }
}

/// Hertz half-width of a line contact [m]: a² = 4 w R / (π E*), with 1/E* = Σ 1/E'_i and the
/// relative radius of curvature R [m] (1/R = 1/R1 ± 1/R2).
pub fn hertz_half_width(w: f64, relative_radius: f64, contact_modulus: f64) -> f64 {
    (4.0 * w * relative_radius / (PI * contact_modulus)).sqrt()
}

/// Contact modulus E* [Pa] of two bodies: 1/E* = 1/E'_1 + 1/E'_2.
pub fn contact_modulus(a: &PlaneMaterial, b: &PlaneMaterial) -> f64 {
    1.0 / (1.0 / a.effective_modulus() + 1.0 / b.effective_modulus())
}

/// Normal displacement (into the material) at offset `x` from the strip centre and depth `z` of
/// a half-plane under a uniform pressure `p` [Pa] on the strip |s| ≤ `half` [m], up to the same
/// constant as [`flamant_normal`]: Flamant's solution integrated over the strip in closed form,
/// with t = x − s: ∫ ½ ln(t² + z²) dt = ½[t ln(t² + z²) − 2t + 2z atan(t/z)] and
/// ∫ t²/(t² + z²) dt = t − z atan(t/z).
pub fn strip_normal(material: &PlaneMaterial, p: f64, half: f64, x: f64, z: f64) -> f64 {
    let g = material.shear_modulus();
    let k = material.kolosov();
    let atan = |t: f64| if z == 0.0 { 0.0 } else { (t / z).atan() };
    let log_term = |t: f64| {
        let r2 = t * t + z * z;
        let t_log = if r2 == 0.0 { 0.0 } else { t * r2.ln() };
        0.5 * (t_log - 2.0 * t + 2.0 * z * atan(t))
    };
    let square_term = |t: f64| t - z * atan(t);
    let (lo, hi) = (x - half, x + half);
    p / (4.0 * PI * g)
        * (-(k + 1.0) * (log_term(hi) - log_term(lo)) - 2.0 * (square_term(hi) - square_term(lo)))
}

/// [`strip_normal`] at the surface (z = 0).
pub fn strip_surface_displacement(material: &PlaneMaterial, p: f64, half: f64, x: f64) -> f64 {
    strip_normal(material, p, half, x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::Plane;

    #[test]
    fn flamant_and_weber_share_the_plane_strain_scale() {
        let m = PlaneMaterial {
            youngs_modulus: 207e9,
            poissons_ratio: 0.3,
            plane: Plane::Strain,
        };
        // Far from the load, u(x,0) − u(x,h) → 2w(1−ν²)/(πE)·ln(√(x²+h²)/x) (the x² term → 0).
        let (w, x, h): (f64, f64, f64) = (1e5, 0.05, 1e-3);
        let exact = 2.0 * w * (1.0 - 0.09) / (PI * 207e9) * ((x * x + h * h).sqrt() / x).ln();
        let approach = flamant_approach(&m, w, x, h);
        let x2 = -2.0 * w / (4.0 * PI * m.shear_modulus()) * (1.0 - x * x / (x * x + h * h));
        assert!((approach - (exact + x2)).abs() < 1e-9 * exact.abs().max(1e-15));
    }

    /// TEST GOAL: the reference tier's near field (uniform strips, each less the line load's
    /// displacement at depth h) adds up, over a Hertz pressure, to Weber–Banaschek's closed
    /// form, which the real-time tier uses. Reference: `weber_approach`; tolerance 0.5% (the
    /// depth point sees the pressure as a line load: error O(a²/h²) ≈ 0.1% at a = h/20, and
    /// 201 strips resolve the ellipse's √ edge to about 0.1%).
    #[test]
    fn strips_over_a_hertz_pressure_add_up_to_weber() {
        let m = PlaneMaterial {
            youngs_modulus: 207e9,
            poissons_ratio: 0.3,
            plane: Plane::Strain,
        };
        let (w, a, h) = (5e5, 4e-5, 8e-4);
        let strips = 201;
        let width = 2.0 * a / strips as f64;
        // Approach of the surface centre to depth h: every strip's share, its load from the
        // elliptic pressure p₀√(1 − s²/a²) at its centre, p₀ = 2w/(πa).
        let p0 = 2.0 * w / (PI * a);
        let approach: f64 = (0..strips)
            .map(|j| {
                let s = -a + (j as f64 + 0.5) * width;
                let load = p0 * (1.0 - (s / a).powi(2)).sqrt() * width;
                strip_surface_displacement(&m, load / width, 0.5 * width, -s)
                    - strip_normal(&m, load / width, 0.5 * width, -s, h)
            })
            .sum();
        let weber = weber_approach(&m, w, a, h);
        assert!(
            (approach / weber - 1.0).abs() < 5e-3,
            "strips {approach:e} m, Weber {weber:e} m"
        );
    }

    /// TEST GOAL: the strip's closed form is Flamant's line load integrated over the strip.
    /// References: far from the strip (|x| ≫ half-width) the line load of the same total,
    /// to O((half/r)²); anywhere, a 2000-point midpoint sum of line loads, to 1e-6 relative
    /// (of the displacement relative to the reference point, which carries the constant).
    #[test]
    fn strip_is_the_integrated_line_load() {
        let m = PlaneMaterial {
            youngs_modulus: 207e9,
            poissons_ratio: 0.3,
            plane: Plane::Strain,
        };
        let (p, half) = (1e9, 1e-4);
        let w = 2.0 * half * p;
        let relative = |f: &dyn Fn(f64, f64) -> f64, x: f64, z: f64| f(x, z) - f(0.0, 1e-3);
        let strip = |x: f64, z: f64| strip_normal(&m, p, half, x, z);
        let sum = |x: f64, z: f64| {
            let n = 2000;
            (0..n)
                .map(|j| {
                    let s = -half + (j as f64 + 0.5) * 2.0 * half / n as f64;
                    flamant_normal(&m, w / n as f64, x - s, z)
                })
                .sum::<f64>()
        };
        for (x, z) in [(0.0, 8e-4), (5e-5, 2e-4), (3e-4, 1e-4), (2e-3, 8e-4)] {
            let (a, b) = (relative(&strip, x, z), relative(&sum, x, z));
            assert!(
                (a - b).abs() < 1e-6 * b.abs(),
                "x {x}, z {z}: {a:e} vs {b:e}"
            );
        }
        let line = |x: f64, z: f64| flamant_normal(&m, w, x, z);
        let far = |f: &dyn Fn(f64, f64) -> f64| f(0.02, 0.0) - f(0.01, 0.0);
        let (a, b) = (far(&strip), far(&line));
        assert!((a - b).abs() < 1e-3 * b.abs(), "far field {a:e} vs {b:e}");
    }
}
