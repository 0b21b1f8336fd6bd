//! Mass and stiffness matrices of the lumped model in Lin & Parker's coordinates, and the
//! constraint transformation of the held coordinates.
//!
//! Full coordinates (3(N+3)), in Lin & Parker's order: carrier, ring, sun (each x, y, u = r·θ,
//! x and y in the carrier-fixed frame), then each planet n (ζ_n radial and η_n tangential at its
//! pin angle ψ_n, u_n = r_p·θ_n). Rotations are measured in the frame that turns with the
//! nominal carrier speed, so a rigid rotation of the whole set strains nothing.
//!
//! Stiffness: K = Σ k b bᵀ over every spring, b the gradient of its deflection (Lin & Parker
//! 1999, eqs. 1–3 and the appendix; ψ_sn = ψ_n − α_s, ψ_rn = ψ_n + α_r):
//!
//! ```text
//! sun–planet mesh   δ_sn = −x_s sin ψ_sn + y_s cos ψ_sn + u_s − ζ_n sin α_s − η_n cos α_s + u_n
//! ring–planet mesh  δ_rn = −x_r sin ψ_rn + y_r cos ψ_rn + u_r + ζ_n sin α_r − η_n cos α_r − u_n
//! planet bearing    δ_ζn = x_c cos ψ_n + y_c sin ψ_n − ζ_n
//!                   δ_ηn = −x_c sin ψ_n + y_c cos ψ_n + u_c − η_n
//! planet torsion    δ_θn = u_n/r_p − u_c/r_c   (on the pin, relative to the carrier; not in L&P)
//! central supports  k_j (x_j² + y_j²) and (k_θj/r_j²) u_j²
//! ```
//!
//! A held coordinate is not a spring but a constraint q = T q_r: a held central coordinate is
//! zero; a held planet pin makes ζ_n, η_n follow the carrier (δ_ζn = δ_ηn = 0); a held planet
//! rotation makes u_n = (r_p/r_c) u_c (no rotation relative to the carrier).

use super::{Hold, ModalParameters, ModesError};
use nalgebra::DMatrix;

pub(crate) const CARRIER: usize = 0;
pub(crate) const RING: usize = 3;
pub(crate) const SUN: usize = 6;
pub(crate) fn planet(n: usize) -> usize {
    9 + 3 * n
}

/// The assembled system in full coordinates with its constraint transformation.
pub(crate) struct System {
    /// Diagonal of the full mass matrix (kg; u-coordinates carry I/r²). Zero where the member
    /// is held and no mass was needed.
    pub mass: Vec<f64>,
    pub stiffness: DMatrix<f64>,
    /// q = T q_r (full × retained).
    pub transform: DMatrix<f64>,
    /// Names of the retained coordinates.
    pub retained: Vec<String>,
}

/// Name of full coordinate `i` for `n` planets.
pub(crate) fn coordinate_name(i: usize) -> String {
    const CENTRAL: [&str; 3] = ["carrier", "ring", "sun"];
    if i < 9 {
        format!("{} {}", CENTRAL[i / 3], ["x", "y", "u"][i % 3])
    } else {
        let n = (i - 9) / 3;
        format!(
            "planet {} {}",
            n + 1,
            ["radial", "tangential", "u"][(i - 9) % 3]
        )
    }
}

pub(crate) fn assemble(p: &ModalParameters) -> Result<System, ModesError> {
    let np = p.planet_angles.len();
    let nf = 9 + 3 * np;
    let mut k = DMatrix::<f64>::zeros(nf, nf);
    // K += s b bᵀ for a sparse gradient b.
    let mut spring = |s: f64, b: &[(usize, f64)]| {
        for &(i, bi) in b {
            for &(j, bj) in b {
                k[(i, j)] += s * bi * bj;
            }
        }
    };
    let (sa, ca) = p.sun_pressure_angle.sin_cos();
    let (sr, cr) = p.ring_pressure_angle.sin_cos();
    let (rp, rc) = (p.planet.radius, p.carrier.radius);
    for (n, &psi) in p.planet_angles.iter().enumerate() {
        let q = planet(n);
        let (ss, cs) = (psi - p.sun_pressure_angle).sin_cos();
        let (sring, cring) = (psi + p.ring_pressure_angle).sin_cos();
        spring(
            p.sun_planet_stiffness,
            &[
                (SUN, -ss),
                (SUN + 1, cs),
                (SUN + 2, 1.0),
                (q, -sa),
                (q + 1, -ca),
                (q + 2, 1.0),
            ],
        );
        spring(
            p.ring_planet_stiffness,
            &[
                (RING, -sring),
                (RING + 1, cring),
                (RING + 2, 1.0),
                (q, sr),
                (q + 1, -cr),
                (q + 2, -1.0),
            ],
        );
        let (s, c) = psi.sin_cos();
        if let Hold::Spring(kp) = p.planet.translational {
            spring(kp, &[(CARRIER, c), (CARRIER + 1, s), (q, -1.0)]);
            spring(
                kp,
                &[
                    (CARRIER, -s),
                    (CARRIER + 1, c),
                    (CARRIER + 2, 1.0),
                    (q + 1, -1.0),
                ],
            );
        }
        if let Hold::Spring(kt) = p.planet.torsional {
            spring(kt, &[(q + 2, 1.0 / rp), (CARRIER + 2, -1.0 / rc)]);
        }
    }
    for (base, m) in [(CARRIER, &p.carrier), (RING, &p.ring), (SUN, &p.sun)] {
        if let Hold::Spring(kt) = m.translational {
            spring(kt, &[(base, 1.0)]);
            spring(kt, &[(base + 1, 1.0)]);
        }
        if let Hold::Spring(kt) = m.torsional {
            spring(kt / (m.radius * m.radius), &[(base + 2, 1.0)]);
        }
    }

    // Independent coordinates and the rows of the dependent ones.
    let mut column = vec![None; nf];
    let mut retained = Vec::new();
    let mut free = |i: usize, column: &mut Vec<Option<usize>>| {
        column[i] = Some(retained.len());
        retained.push(coordinate_name(i));
    };
    for (base, m) in [(CARRIER, &p.carrier), (RING, &p.ring), (SUN, &p.sun)] {
        if m.translational != Hold::Fixed {
            free(base, &mut column);
            free(base + 1, &mut column);
        }
        if m.torsional != Hold::Fixed {
            free(base + 2, &mut column);
        }
    }
    for n in 0..np {
        let q = planet(n);
        if p.planet.translational != Hold::Fixed {
            free(q, &mut column);
            free(q + 1, &mut column);
        }
        if p.planet.torsional != Hold::Fixed {
            free(q + 2, &mut column);
        }
    }
    let nr = retained.len();
    if nr == 0 {
        return Err(ModesError::NothingFree);
    }
    let mut t = DMatrix::<f64>::zeros(nf, nr);
    for (i, c) in column.iter().enumerate() {
        if let Some(c) = c {
            t[(i, *c)] = 1.0;
        }
    }
    // Dependent planet rows, from the carrier's (already final) rows.
    let carrier_row = |t: &DMatrix<f64>, d: usize| t.row(CARRIER + d).clone_owned();
    for (n, &psi) in p.planet_angles.iter().enumerate() {
        let q = planet(n);
        let (s, c) = psi.sin_cos();
        let (cx, cy, cu) = (carrier_row(&t, 0), carrier_row(&t, 1), carrier_row(&t, 2));
        if p.planet.translational == Hold::Fixed {
            t.set_row(q, &(&cx * c + &cy * s));
            t.set_row(q + 1, &(&cx * (-s) + &cy * c + &cu));
        }
        if p.planet.torsional == Hold::Fixed {
            t.set_row(q + 2, &(&cu * (rp / rc)));
        }
    }

    // Masses of the coordinates that move.
    let mut mass = vec![0.0; nf];
    let members = [
        (CARRIER, &p.carrier, "carrier"),
        (RING, &p.ring, "ring"),
        (SUN, &p.sun, "sun"),
    ];
    let moves = |i: usize| t.row(i).iter().any(|v| *v != 0.0);
    let need = |value: Option<f64>, field: String| value.ok_or(ModesError::MissingMass { field });
    for (base, m, name) in members {
        for d in 0..2 {
            if moves(base + d) {
                mass[base + d] = need(m.mass, format!("modes.masses.{name}.mass"))?;
            }
        }
        if moves(base + 2) {
            let j = need(
                m.polar_moment_of_inertia,
                format!("modes.masses.{name}.polar_moment_of_inertia"),
            )?;
            mass[base + 2] = j / (m.radius * m.radius);
        }
    }
    for n in 0..np {
        let q = planet(n);
        for d in 0..2 {
            if moves(q + d) {
                mass[q + d] = need(p.planet.mass, "modes.masses.planet.mass".into())?;
            }
        }
        if moves(q + 2) {
            let j = need(
                p.planet.polar_moment_of_inertia,
                "modes.masses.planet.polar_moment_of_inertia".into(),
            )?;
            mass[q + 2] = j / (rp * rp);
        }
    }
    Ok(System {
        mass,
        stiffness: k,
        transform: t,
        retained,
    })
}
