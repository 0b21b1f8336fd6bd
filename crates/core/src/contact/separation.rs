//! Rigid (unloaded) separation of every candidate tooth pair of a mesh, from the true involute
//! geometry at the current poses, with every manufacturing error applied geometrically.
//!
//! Involute flanks of two gears touch on a line tangent to both base circles (the line of
//! action), and a flank crosses that line at a roll length that is linear in the gear's
//! rotation. So the gap of a tooth pair is exact and cheap: for external gears
//! g = ℓ − L_A − L_B, for the internal ring g = L_A − ℓ − L_B, with ℓ the distance between the
//! tangent points and L the roll lengths (DESIGN.md §3, real-time tier: one point per pair).
//!
//! A flank family is the set of same-side flanks of a gear. Unwinding clockwise (`Cw`) the
//! flank point is T + L·e(τ), counter-clockwise (`Ccw`) T − L·e(τ), where T = C + r_b·u(τ) is the
//! tangent point at angle τ and e(τ) the counter-clockwise tangent. An external gear's upper
//! flank (positive-angle side of its tooth) is `Cw`, its lower `Ccw`; the ring's the reverse.

use crate::geometry::{Gear, GearKind};
use std::f64::consts::PI;

/// Which flanks of a mesh: the loaded side when the sun drives, or the back side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Drive,
    Coast,
}

/// What the separation needs to know of a gear's flanks.
#[derive(Debug, Clone)]
pub struct Flanks {
    pub kind: GearKind,
    pub teeth: usize,
    pub base_radius: f64,
    /// Radius at which thickness errors are defined (reference circle) [m].
    pub reference_radius: f64,
    /// Base angle of tooth 0's upper flank in the gear frame [rad].
    upper_base_angle: f64,
    /// Active involute extent as roll lengths [m]: (form or tip, whichever is inside; the other).
    pub roll_range: (f64, f64),
}

impl Flanks {
    pub fn of(gear: &Gear) -> Flanks {
        let roll = |r: f64| {
            (r * r - gear.base_radius * gear.base_radius)
                .max(0.0)
                .sqrt()
        };
        let (inner, outer) = match gear.kind {
            GearKind::External => (gear.form_radius, gear.tip_radius),
            GearKind::Internal => (gear.tip_radius, gear.form_radius),
        };
        let upper_base_angle = match gear.kind {
            GearKind::External => gear.base_half_angle(),
            GearKind::Internal => PI / gear.teeth as f64 - gear.base_half_angle(),
        };
        Flanks {
            kind: gear.kind,
            teeth: gear.teeth,
            base_radius: gear.base_radius,
            reference_radius: gear.reference_radius,
            upper_base_angle,
            roll_range: (roll(inner), roll(outer)),
        }
    }

    /// Base angle (global) of tooth 0's flank of family σ (−1 `Cw`, +1 `Ccw`), nominal thickness.
    fn base_angle(&self, sigma: f64, orientation: f64) -> f64 {
        if self.is_upper(sigma) {
            orientation + self.upper_base_angle
        } else {
            orientation - self.upper_base_angle
        }
    }

    /// Change of a flank's base angle when its tooth is `thickness` thicker at the reference
    /// circle: both flanks turn outward by Δs/(2r) about the gear centre (paper §2).
    fn thickness_shift(&self, sigma: f64, thickness: f64) -> f64 {
        let outward = thickness / (2.0 * self.reference_radius);
        if self.is_upper(sigma) {
            outward
        } else {
            -outward
        }
    }

    /// The upper flank is `Cw` on an external gear and `Ccw` on the ring.
    fn is_upper(&self, sigma: f64) -> bool {
        match self.kind {
            GearKind::External => sigma < 0.0,
            GearKind::Internal => sigma > 0.0,
        }
    }
}

/// Pose of the two gears of a mesh: the centres of their teeth (axis + position error + runout)
/// and the orientations of their tooth 0 axes, global frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshPose {
    pub a_centre: [f64; 2],
    pub a_angle: f64,
    pub b_centre: [f64; 2],
    pub b_angle: f64,
}

/// One candidate tooth pair: A is the sun or the ring, B the planet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairSeparation {
    pub side: Side,
    pub a_tooth: usize,
    pub b_tooth: usize,
    /// Unloaded normal separation [m]; negative means the rigid flanks overlap.
    pub gap: f64,
    /// Roll length of the contact point on A's and on B's flank [m].
    pub a_roll: f64,
    pub b_roll: f64,
    /// Contact point, global frame [m].
    pub point: [f64; 2],
    /// Gradient of the gap with respect to (A x, A y, A θ, B x, B y, B θ) [m/m, m/rad]:
    /// the contact load λ acts on the bodies as λ times these components.
    pub gradient: [f64; 6],
}

// `floor`, `ceil` and `round` of a tooth count: exact integer versions of `x.floor() as i64`,
// `x.ceil() as i64` and `x.round() as i64` (saturating, as those casts are; truncation is one
// instruction, the float functions are library calls on baseline x86-64).
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

fn ceil_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) < x {
        t.saturating_add(1)
    } else {
        t
    }
}

/// Half away from zero, as `f64::round`.
fn round_i64(x: f64) -> i64 {
    let t = x as i64;
    let rest = x - t as f64;
    if rest >= 0.5 {
        t.saturating_add(1)
    } else if rest <= -0.5 {
        t.saturating_sub(1)
    } else {
        t
    }
}

fn e(tau: f64) -> [f64; 2] {
    [-tau.sin(), tau.cos()]
}

/// Appends every candidate pair of one mesh (both sides) to `out`, until `out` holds `max`.
/// `a_thickness[k]`, `b_thickness[k]`: thickness error of each tooth [m] (empty: none).
/// Returns false if some pair did not fit (dropped), or if the centres are too close for
/// the base circles to have a common tangent (the caller reports the mesh).
pub fn mesh_pairs(
    a: &Flanks,
    b: &Flanks,
    pose: &MeshPose,
    a_thickness: &[f64],
    b_thickness: &[f64],
    out: &mut Vec<PairSeparation>,
    max: usize,
) -> bool {
    let internal = a.kind == GearKind::Internal;
    let d = [
        pose.b_centre[0] - pose.a_centre[0],
        pose.b_centre[1] - pose.a_centre[1],
    ];
    let distance = d[0].hypot(d[1]);
    let delta = d[1].atan2(d[0]);
    let cos_alpha = if internal {
        (a.base_radius - b.base_radius) / distance
    } else {
        (a.base_radius + b.base_radius) / distance
    };
    if cos_alpha.is_nan() || cos_alpha.abs() >= 1.0 {
        return false;
    }
    let alpha = cos_alpha.acos();
    let ell = distance * alpha.sin();
    let pb = 2.0 * PI * a.base_radius / a.teeth as f64;
    let thickness = |t: &[f64], k: usize| t.get(k).copied().unwrap_or(0.0);
    let mut complete = true;
    for side in [Side::Drive, Side::Coast] {
        // External: drive flanks are Cw on the tangent at δ − α; internal: Ccw on δ + α.
        let (tau_a, sigma) = match (internal, side) {
            (false, Side::Drive) => (delta - alpha, -1.0),
            (false, Side::Coast) => (delta + alpha, 1.0),
            (true, Side::Drive) => (delta + alpha, 1.0),
            (true, Side::Coast) => (delta - alpha, -1.0),
        };
        let tau_b = if internal { tau_a } else { tau_a + PI };
        let n = {
            let t = e(tau_a);
            [-sigma * t[0], -sigma * t[1]]
        };
        let t_a = [
            pose.a_centre[0] + a.base_radius * tau_a.cos(),
            pose.a_centre[1] + a.base_radius * tau_a.sin(),
        ];
        // Roll length of a gear's tooth 0 flank on this line: L = σ r_b (τ − β); tooth k sits
        // one base pitch further per tooth: L_k = L_0 − σ p_b k, less σ r_b × its thickness shift.
        let l_a0 = sigma * a.base_radius * (tau_a - a.base_angle(sigma, pose.a_angle));
        let l_b0 = sigma * b.base_radius * (tau_b - b.base_angle(sigma, pose.b_angle));
        let (lo, hi) = a.roll_range;
        // Teeth k of A with lo ≤ L_0 − σ p_b k ≤ hi.
        let (k_from, k_to) = if sigma > 0.0 {
            ((l_a0 - hi) / pb, (l_a0 - lo) / pb)
        } else {
            ((lo - l_a0) / pb, (hi - l_a0) / pb)
        };
        let (k_first, k_last) = (ceil_i64(k_from), floor_i64(k_to));
        // k mod z, stepped with k (a remainder per tooth costs a division).
        let mut ka = k_first.rem_euclid(a.teeth as i64) as usize;
        for k in k_first..=k_last {
            if k > k_first {
                ka += 1;
                if ka == a.teeth {
                    ka = 0;
                }
            }
            let l_a = l_a0
                - sigma * pb * k as f64
                - sigma * a.base_radius * a.thickness_shift(sigma, thickness(a_thickness, ka));
            // Where B's flank must be to meet this one, and the B tooth nearest to it.
            let target = if internal { l_a - ell } else { ell - l_a };
            if target < b.roll_range.0 || target > b.roll_range.1 {
                continue;
            }
            let kb = round_i64((l_b0 - target) / (sigma * pb));
            let kb_index = kb.rem_euclid(b.teeth as i64) as usize;
            let l_b = l_b0
                - sigma * pb * kb as f64
                - sigma
                    * b.base_radius
                    * b.thickness_shift(sigma, thickness(b_thickness, kb_index));
            let gap = if internal {
                l_a - ell - l_b
            } else {
                ell - l_a - l_b
            };
            // ∂L/∂θ = −σ r_b; translations move the flanks along n.
            let gradient = if internal {
                [
                    n[0],
                    n[1],
                    -sigma * a.base_radius,
                    -n[0],
                    -n[1],
                    sigma * b.base_radius,
                ]
            } else {
                [
                    -n[0],
                    -n[1],
                    sigma * a.base_radius,
                    n[0],
                    n[1],
                    sigma * b.base_radius,
                ]
            };
            if out.len() >= max {
                complete = false;
                continue;
            }
            out.push(PairSeparation {
                side,
                a_tooth: ka,
                b_tooth: kb_index,
                gap,
                a_roll: l_a,
                b_roll: l_b,
                point: [t_a[0] + l_a * n[0], t_a[1] + l_a * n[1]],
                gradient,
            });
        }
    }
    complete
}

#[cfg(test)]
mod tests {
    use super::*;

    /// TEST GOAL: the integer floor, ceil and round are the float functions cast to i64.
    /// Reference: `f64::floor`, `ceil`, `round` and the saturating cast, on integers, halves,
    /// their neighbours one ulp away, large magnitudes and non-finite values.
    #[test]
    fn integer_floor_ceil_round_match_the_float_functions() {
        let mut xs = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            9.3e18,
            -9.3e18,
        ];
        for k in -40..=40 {
            for base in [
                k as f64,
                k as f64 + 0.5,
                k as f64 * 1.0e15 + 0.5,
                k as f64 * 2.0f64.powi(52),
            ] {
                xs.extend([
                    base,
                    base.next_up(),
                    base.next_down(),
                    base + 0.25,
                    base - 0.25,
                ]);
            }
        }
        for x in xs {
            assert_eq!(floor_i64(x), x.floor() as i64, "floor {x:e}");
            assert_eq!(ceil_i64(x), x.ceil() as i64, "ceil {x:e}");
            assert_eq!(round_i64(x), x.round() as i64, "round {x:e}");
        }
    }
}
