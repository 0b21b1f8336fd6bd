//! The integrator: what the time scheme fixes once for the whole run, as a time control
//! precomputes it: the masses M, the bearing stiffness K, the Rayleigh damping C, the scheme's
//! coefficients (HHT-α's α, β, γ or the SDIRK tableau) and the inverse of the constant
//! effective stiffness K_eff, held dofs eliminated, in the sparse forms the steps read.

use super::scheme::{self, Tableau};
use super::{CARRIER, ModelError, SUN, dof_bit, planet_dof};
use crate::config::GearboxConfig;
use crate::fe::tables::Tables;
use crate::geometry::GearSet;

/// Mass [kg] and polar moment of inertia about the body's own axis [kg·m²].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MassProperties {
    pub mass: f64,
    pub polar_moment_of_inertia: f64,
}

/// The bodies' mass properties as the model uses them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BodyMasses {
    pub sun: MassProperties,
    /// Each planet.
    pub planet: MassProperties,
    /// From the configuration (not derivable from gear data) when the carrier sits on a
    /// bearing; `None` when it is held (`bearings.carrier: fixed`). The model uses only its mass.
    pub carrier: Option<MassProperties>,
    /// The ring is held in the model; `modes` uses these when it floats the ring.
    pub ring: MassProperties,
}

/// Masses and inertias of the meshed bodies from the FE geometry and the density (DESIGN.md
/// §3); the carrier's from the configuration. One source for `Model::new` and `modes`.
pub fn body_masses(cfg: &GearboxConfig, tables: &Tables) -> BodyMasses {
    let rho = cfg.material.density.si();
    let of = |t: &crate::fe::tables::GearTables| MassProperties {
        mass: t.mass(rho),
        polar_moment_of_inertia: t.polar_moment_of_inertia(rho),
    };
    BodyMasses {
        sun: of(&tables.sun),
        planet: of(&tables.planet),
        carrier: cfg.carrier.map(|c| MassProperties {
            mass: c.mass.si(),
            polar_moment_of_inertia: c.polar_moment_of_inertia.si(),
        }),
        ring: of(&tables.ring),
    }
}

/// M, K, C, the scheme and K_eff⁻¹ (DESIGN.md §3), fixed at `Model::new`.
pub(super) struct Integrator {
    /// Degrees of freedom (5 + 3 per planet).
    pub(super) n: usize,
    pub(super) dt: f64,
    /// HHT-α's coefficients (used when `tableau` is `None`).
    pub(super) alpha: f64,
    pub(super) beta: f64,
    pub(super) gamma: f64,
    /// The SDIRK scheme's tableau (`None` for HHT-α).
    pub(super) tableau: Option<Tableau>,
    /// The diagonal of M.
    pub(super) mass: Vec<f64>,
    pub(super) stiffness: SparseRows,
    pub(super) damping: SparseRows,
    /// The non-zeros of K_eff⁻¹ by row.
    pub(super) k_eff_inv_rows: SparseRows,
    /// The non-zeros of K_eff⁻¹ by column: row j holds (i, K_eff⁻¹[i][j]).
    pub(super) k_eff_inv_columns: SparseRows,
    /// For each dof j, the rows i with K_eff⁻¹[i][j] ≠ 0 ([`dof_bit`] mask).
    pub(super) inverse_reach: Vec<u64>,
    /// Translational bearing stiffness of the sun, the carrier and each planet [N/m].
    pub(super) bearing: [f64; 3],
    /// The carrier is held in translation (`bearings.carrier: fixed`): its x, y stay zero.
    pub(super) carrier_held: bool,
}

impl Integrator {
    /// The integrator of `cfg` for its gear set `set` and FE tables.
    pub(super) fn new(
        cfg: &GearboxConfig,
        set: &GearSet,
        tables: &Tables,
    ) -> Result<Integrator, ModelError> {
        let planets = set.planets.len();
        let n = 5 + 3 * planets;
        let bodies = body_masses(cfg, tables);
        let (ms, js) = (bodies.sun.mass, bodies.sun.polar_moment_of_inertia);
        let (mp, jp) = (bodies.planet.mass, bodies.planet.polar_moment_of_inertia);
        // A held carrier's x, y are eliminated below; its unit "mass" only keeps K_eff regular.
        let carrier_held = cfg.bearings.carrier.bearing().is_none();
        let mc = bodies.carrier.map_or(1.0, |c| c.mass);
        let mut mass = vec![0.0; n];
        mass[..3].copy_from_slice(&[ms, ms, js]);
        mass[3..5].copy_from_slice(&[mc, mc]);
        for i in 0..planets {
            mass[planet_dof(i)..planet_dof(i) + 3].copy_from_slice(&[mp, mp, jp]);
        }
        let bs = cfg.bearings.sun.translational_stiffness.si();
        let bc = cfg
            .bearings
            .carrier
            .bearing()
            .map_or(0.0, |b| b.translational_stiffness.si());
        let bp = cfg.bearings.planet.translational_stiffness.si();
        let mut stiffness = vec![0.0; n * n];
        let mut add = |i: usize, j: usize, v: f64| stiffness[i * n + j] += v;
        for d in 0..2 {
            add(SUN + d, SUN + d, bs);
            add(CARRIER + d, CARRIER + d, bc);
        }
        add(SUN + 2, SUN + 2, cfg.bearings.sun.rotational_stiffness.si());
        for i in 0..planets {
            let p = planet_dof(i);
            for d in 0..2 {
                add(p + d, p + d, bp);
                add(CARRIER + d, CARRIER + d, bp);
                add(p + d, CARRIER + d, -bp);
                add(CARRIER + d, p + d, -bp);
            }
            add(p + 2, p + 2, cfg.bearings.planet.rotational_stiffness.si());
        }
        let (mu, eta) = (
            cfg.damping.mass_coefficient.si(),
            cfg.damping.stiffness_coefficient.si(),
        );
        let damping: Vec<f64> = (0..n * n)
            .map(|k| {
                eta * stiffness[k]
                    + if k / n == k % n {
                        mu * mass[k / n]
                    } else {
                        0.0
                    }
            })
            .collect();
        let dt = cfg.solver.time_step.si();
        let alpha = cfg.solver.hht_alpha;
        let beta = (1.0 - alpha).powi(2) / 4.0;
        let gamma = 0.5 - alpha;
        let stages = scheme::Tableau::of(cfg.solver.scheme).map(|t| scheme::Stages::new(t, n, dt));
        let k_eff = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let m = if i == j { mass[i] } else { 0.0 };
            match &stages {
                None => {
                    m / (beta * dt * dt)
                        + (1.0 + alpha)
                            * (stiffness[i * n + j] + gamma / (beta * dt) * damping[i * n + j])
                }
                Some(stages) => {
                    let (cm, cc) = stages.k_eff_coefficients();
                    cm * m + cc * damping[i * n + j] + stiffness[i * n + j]
                }
            }
        });
        let held: &[usize] = if carrier_held {
            &[CARRIER, CARRIER + 1]
        } else {
            &[]
        };
        let k_eff_inv = constrained_inverse(k_eff, held)?;
        Ok(Integrator {
            n,
            dt,
            alpha,
            beta,
            gamma,
            tableau: stages.map(|s| s.tableau),
            mass,
            stiffness: SparseRows::of(&stiffness, n),
            damping: SparseRows::of(&damping, n),
            inverse_reach: (0..n)
                .map(|j| {
                    (0..n)
                        .filter(|&i| k_eff_inv[i * n + j] != 0.0)
                        .fold(0, |m, i| m | dof_bit(i))
                })
                .collect(),
            k_eff_inv_columns: SparseRows::of(
                &(0..n * n)
                    .map(|k| k_eff_inv[(k % n) * n + k / n])
                    .collect::<Vec<_>>(),
                n,
            ),
            k_eff_inv_rows: SparseRows::of(&k_eff_inv, n),
            bearing: [bs, bc, bp],
            carrier_held,
        })
    }

    /// The solves of a step: one for HHT-α, one per stage for SDIRK.
    pub(super) fn solves(&self) -> usize {
        self.tableau.map_or(1, |t| t.stages)
    }

    /// The instant of solve `i` as a fraction of the step: the end for HHT-α, the stage's c_i
    /// for SDIRK.
    pub(super) fn instant(&self, i: usize) -> f64 {
        self.tableau.map_or(1.0, |t| t.c[i])
    }
}

/// K_eff⁻¹, row-major, with the degrees of freedom `held` eliminated: the inverse of the free
/// block, zero in the held rows and columns, so that a held dof's free solution, contact
/// displacement, and hence displacement, velocity and acceleration stay exactly zero.
fn constrained_inverse(
    mut k_eff: nalgebra::DMatrix<f64>,
    held: &[usize],
) -> Result<Vec<f64>, ModelError> {
    let n = k_eff.nrows();
    for &h in held {
        k_eff.row_mut(h).fill(0.0);
        k_eff.column_mut(h).fill(0.0);
        k_eff[(h, h)] = 1.0;
    }
    let mut inv = k_eff.try_inverse().ok_or(ModelError::Singular)?;
    for &h in held {
        inv[(h, h)] = 0.0;
    }
    Ok((0..n * n).map(|k| inv[(k / n, k % n)]).collect())
}

/// A square matrix's non-zeros row by row, in column order. The bearing stiffness and the
/// Rayleigh damping couple each dof with a few others only, so their products each step need
/// a fraction of the dense work; the sums run in the dense order with the zeros left out, so
/// they are the same to the bit.
#[derive(Debug, Clone)]
pub(super) struct SparseRows {
    start: Vec<usize>,
    entries: Vec<(usize, f64)>,
}

impl SparseRows {
    fn of(dense: &[f64], n: usize) -> SparseRows {
        let mut start = vec![0];
        let mut entries = Vec::new();
        for row in dense.chunks_exact(n) {
            entries.extend(
                row.iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(j, v)| (j, *v)),
            );
            start.push(entries.len());
        }
        SparseRows { start, entries }
    }

    /// Row `i`'s non-zeros (column, value).
    pub(super) fn row(&self, i: usize) -> &[(usize, f64)] {
        &self.entries[self.start[i]..self.start[i + 1]]
    }

    /// Row `i` times `x`.
    pub(super) fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        self.entries[self.start[i]..self.start[i + 1]]
            .iter()
            .map(|&(j, a)| a * x[j])
            .sum()
    }
}
