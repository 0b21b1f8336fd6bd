//! [`GearModel`]: one gear meshed, supported and factorised, and the unit-load FE solutions
//! from which its [`GearTables`] are computed.

use super::{Flank, GearTables, NEIGHBOURS, TEETH};
use crate::config::FeSettings;
use crate::fe::FeError;
use crate::fe::element::{self, PlaneMaterial};
use crate::fe::mesher::{GearMesh, mesh_gear};
use crate::fe::system::System;
use crate::geometry::{Gear, GearKind};
use std::f64::consts::PI;

/// A meshed, supported and factorised gear: computes unit-load solutions.
pub struct GearModel {
    pub mesh: GearMesh,
    pub system: System,
    pub material: PlaneMaterial,
    pub settings: FeSettings,
    gear: Gear,
}

/// A linear functional of the solution: Σ coefficient · solution[equation].
#[derive(Debug, Clone, Default)]
struct Probe {
    terms: Vec<(usize, f64)>,
}

impl Probe {
    fn eval(&self, sol: &[f64]) -> f64 {
        self.terms.iter().map(|&(e, c)| c * sol[e]).sum()
    }
}

impl GearModel {
    /// Meshes, assembles and factorises `gear`.
    pub fn new(
        gear: &Gear,
        settings: &FeSettings,
        material: PlaneMaterial,
    ) -> Result<GearModel, FeError> {
        let mesh = mesh_gear(gear, settings)?;
        let mut system = System::new(gear.name, &mesh.mesh, &mesh.map)?;
        system.assemble_into(&mesh.mesh, &material)?;
        system.factorize()?;
        Ok(GearModel {
            mesh,
            system,
            material,
            settings: settings.clone(),
            gear: gear.clone(),
        })
    }

    fn candidates(&self, tooth: i64) -> Vec<usize> {
        let mut c = Vec::new();
        for k in tooth - 1..=tooth + 1 {
            c.extend(self.mesh.sector_elements(k));
        }
        c
    }

    fn locate(&self, p: [f64; 2], tooth: i64, what: &str) -> Result<(usize, f64, f64), FeError> {
        self.mesh
            .mesh
            .locate(p, &self.candidates(tooth))
            .ok_or_else(|| FeError::Input {
                gear: self.gear.name.to_string(),
                message: format!(
                    "{what} at ({:.4}, {:.4}) mm lies outside the mesh",
                    p[0] * 1e3,
                    p[1] * 1e3
                ),
            })
    }

    /// Flank point of tooth `tooth` at radius r: position and outward normal.
    pub fn flank_point(&self, tooth: i64, flank: Flank, r: f64) -> ([f64; 2], [f64; 2]) {
        let q = self.gear.profile.involute_point(r);
        self.place(tooth, flank, q.position, q.normal)
    }

    fn place(&self, tooth: i64, flank: Flank, p: [f64; 2], n: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let s = flank.sign();
        let a = 2.0 * PI * tooth as f64 / self.gear.teeth as f64;
        let rot = |v: [f64; 2]| {
            let (sn, c) = a.sin_cos();
            [c * v[0] - sn * v[1], sn * v[0] + c * v[1]]
        };
        (rot([p[0], s * p[1]]), rot([n[0], s * n[1]]))
    }

    /// Probe of the displacement at `p` along `dir`.
    fn displacement_probe(&self, p: [f64; 2], dir: [f64; 2], tooth: i64) -> Result<Probe, FeError> {
        let (e, xi, eta) = self.locate(p, tooth, "a flank probe point")?;
        let (n, _) = element::shape(xi, eta);
        let mut probe = Probe::default();
        for (i, &node) in self.mesh.mesh.elements[e].iter().enumerate() {
            for (d, &dd) in dir.iter().enumerate() {
                for &(eq, c) in self.system.dof_terms(2 * node + d) {
                    probe.terms.push((eq as usize, c * n[i] * dd));
                }
            }
        }
        Ok(probe)
    }

    /// Probe of the tangential stress at boundary point `p` with outward normal `normal`,
    /// averaged over the elements that share the point (a node or an edge).
    fn tangential_stress_probe(
        &self,
        p: [f64; 2],
        normal: [f64; 2],
        tooth: i64,
    ) -> Result<Probe, FeError> {
        let found = self.mesh.mesh.locate_all(p, &self.candidates(tooth), 1e-9);
        if found.is_empty() {
            return Err(FeError::Input {
                gear: self.gear.name.to_string(),
                message: format!(
                    "a fillet point at ({:.4}, {:.4}) mm lies outside the mesh",
                    p[0] * 1e3,
                    p[1] * 1e3
                ),
            });
        }
        let d = self.material.d_matrix();
        let t = [-normal[1], normal[0]];
        // σ_tt = t·σ·t = w·(D ε), w = (t_x², t_y², 2 t_x t_y).
        let w = [t[0] * t[0], t[1] * t[1], 2.0 * t[0] * t[1]];
        let wd: Vec<f64> = (0..3)
            .map(|c| (0..3).map(|r| w[r] * d[r][c]).sum())
            .collect();
        let share = 1.0 / found.len() as f64;
        let mut probe = Probe::default();
        for &(e, xi, eta) in &found {
            let c = self.mesh.mesh.element_coords(e);
            let Some((_, dg, _)) = element::global_derivatives(&c, xi, eta) else {
                return Err(FeError::DegenerateElement {
                    gear: self.gear.name.to_string(),
                    element: e,
                    ratio: -1.0,
                    limit: crate::fe::mesh::MIN_JACOBIAN_RATIO,
                    x_mm: p[0] * 1e3,
                    y_mm: p[1] * 1e3,
                });
            };
            for (i, &node) in self.mesh.mesh.elements[e].iter().enumerate() {
                // ε = (∂u_x/∂x, ∂u_y/∂y, ∂u_x/∂y + ∂u_y/∂x)
                let gx = wd[0] * dg[i][0] + wd[2] * dg[i][1];
                let gy = wd[1] * dg[i][1] + wd[2] * dg[i][0];
                for (dir, g) in [(0, gx), (1, gy)] {
                    for &(eq, cf) in self.system.dof_terms(2 * node + dir) {
                        probe.terms.push((eq as usize, share * cf * g));
                    }
                }
            }
        }
        Ok(probe)
    }

    /// Adds a unit line load [N/m] at boundary point `p` along `dir` into `load` (equation
    /// space), as consistent nodal forces of the element edge that contains it.
    fn add_point_load(
        &self,
        p: [f64; 2],
        dir: [f64; 2],
        tooth: i64,
        load: &mut [f64],
    ) -> Result<(), FeError> {
        let (e, xi, eta) = self.locate(p, tooth, "a load point")?;
        let (n, _) = element::shape(xi, eta);
        for (i, &node) in self.mesh.mesh.elements[e].iter().enumerate() {
            for (d, &dd) in dir.iter().enumerate() {
                self.system.add_nodal_force(2 * node + d, n[i] * dd, load);
            }
        }
        Ok(())
    }

    /// Roll samples: uniform in roll length over the involute flank, slightly inside its ends
    /// so the sample points lie on the involute. Returns (roll lengths [m], radii [m]).
    pub fn roll_samples(&self) -> (Vec<f64>, Vec<f64>) {
        let g = &self.gear;
        let n = self.settings.roll_samples.max(3) as usize;
        let rho = |r: f64| (r * r - g.base_radius * g.base_radius).max(0.0).sqrt();
        let (lo, hi) = {
            let (a, b) = (rho(g.form_radius), rho(g.tip_radius));
            (a.min(b), a.max(b))
        };
        let margin = 1e-6 * (hi - lo);
        let roll: Vec<f64> = (0..n)
            .map(|i| lo + margin + (hi - lo - 2.0 * margin) * i as f64 / (n - 1) as f64)
            .collect();
        let radius = roll
            .iter()
            .map(|r| (g.base_radius.powi(2) + r * r).sqrt())
            .collect();
        (roll, radius)
    }

    /// Solves the unit load at (flank, radius) on tooth 0 and returns nodal displacements [m]
    /// per unit line load [N/m].
    pub fn unit_load_solution(
        &mut self,
        flank: Flank,
        radius: f64,
    ) -> Result<Vec<[f64; 2]>, FeError> {
        let (p, n) = self.flank_point(0, flank, radius);
        let mut load = vec![0.0; self.system.equations()];
        self.add_point_load(p, [-n[0], -n[1]], 0, &mut load)?;
        self.system.solve_in_place(&mut load, 1);
        let mut u = vec![[0.0; 2]; self.mesh.mesh.nodes.len()];
        self.system.expand_into(&load, &mut u);
        Ok(u)
    }

    /// Direct solve (no table, no interpolation): the fillet tangential stress [Pa per N/m of
    /// line load] at fillet parameters `ts` on side `side` of tooth 0 for a unit normal line
    /// load on tooth 0's `flank` at radius `load_radius` [m]. For checks of the tables.
    pub fn fillet_stress_direct(
        &mut self,
        flank: Flank,
        load_radius: f64,
        side: Flank,
        ts: &[f64],
    ) -> Result<Vec<f64>, FeError> {
        let mut probes = Vec::with_capacity(ts.len());
        for &t in ts {
            let q = self
                .gear
                .profile
                .fillet_point(t)
                .ok_or_else(|| FeError::Input {
                    gear: self.gear.name.to_string(),
                    message: format!("fillet point t = {t:.3} cannot be evaluated"),
                })?;
            let (p, nn) = self.place(0, side, q.position, q.normal);
            probes.push(self.tangential_stress_probe(p, nn, 0)?);
        }
        let sol = self.unit_load_equations(flank, load_radius)?;
        Ok(probes.iter().map(|p| p.eval(&sol)).collect())
    }

    /// Direct solve (no table, no interpolation): the structural compliance [m²/N, per unit
    /// line load] read as the tables read it — displacement along the inward normal at depth h
    /// under tooth `tooth`'s `at_flank` at radius `at_radius` for a unit normal line load on
    /// tooth 0's `flank` at `load_radius`. For checks of the tables' interpolation.
    pub fn structural_compliance_direct(
        &mut self,
        flank: Flank,
        load_radius: f64,
        tooth: i64,
        at_flank: Flank,
        at_radius: f64,
    ) -> Result<f64, FeError> {
        let h = self.settings.contact_depth.si();
        let (p, nn) = self.flank_point(tooth, at_flank, at_radius);
        let probe = self.displacement_probe(
            [p[0] - h * nn[0], p[1] - h * nn[1]],
            [-nn[0], -nn[1]],
            tooth,
        )?;
        let sol = self.unit_load_equations(flank, load_radius)?;
        Ok(probe.eval(&sol))
    }

    fn unit_load_equations(&mut self, flank: Flank, radius: f64) -> Result<Vec<f64>, FeError> {
        let (p, n) = self.flank_point(0, flank, radius);
        let mut load = vec![0.0; self.system.equations()];
        self.add_point_load(p, [-n[0], -n[1]], 0, &mut load)?;
        self.system.solve_in_place(&mut load, 1);
        Ok(load)
    }

    /// Major principal stress at each element centre [Pa] for nodal displacements `u`.
    pub fn element_principal_stress(&self, u: &[[f64; 2]]) -> Vec<f64> {
        let d = self.material.d_matrix();
        (0..self.mesh.mesh.elements.len())
            .map(|e| {
                let c = self.mesh.mesh.element_coords(e);
                let ue: [[f64; 2]; 9] = std::array::from_fn(|i| u[self.mesh.mesh.elements[e][i]]);
                let s = element::stress_at(&c, &ue, &d, 0.0, 0.0).unwrap_or([0.0; 3]);
                let (m, r) = (
                    0.5 * (s[0] + s[1]),
                    (0.25 * (s[0] - s[1]).powi(2) + s[2] * s[2]).sqrt(),
                );
                // The larger in magnitude, signed: tension and compression both show.
                if (m + r).abs() >= (m - r).abs() {
                    m + r
                } else {
                    m - r
                }
            })
            .collect()
    }

    /// Computes the influence tables (all load cases solved together).
    pub fn tables(&mut self, face_width: f64) -> Result<GearTables, FeError> {
        let g = self.gear.clone();
        let h = self.settings.contact_depth.si();
        let (roll, radius) = self.roll_samples();
        let n = roll.len();
        let nf = self.settings.fillet_samples.max(3) as usize;
        let fillet_t: Vec<f64> = (0..nf).map(|m| m as f64 / (nf - 1) as f64).collect();
        let mut fillet_pts = Vec::with_capacity(nf);
        for &t in &fillet_t {
            let q = g.profile.fillet_point(t).ok_or_else(|| FeError::Input {
                gear: g.name.to_string(),
                message: format!("fillet point t = {t:.3} cannot be evaluated"),
            })?;
            fillet_pts.push(q);
        }
        // Probes, in table order [tooth][flank][sample].
        let mut disp = Vec::with_capacity(TEETH * 2 * n);
        let mut stress = Vec::with_capacity(TEETH * 2 * nf);
        for k in -NEIGHBOURS..=NEIGHBOURS {
            for f in Flank::BOTH {
                for &r in &radius {
                    let (p, nn) = self.flank_point(k, f, r);
                    disp.push(self.displacement_probe(
                        [p[0] - h * nn[0], p[1] - h * nn[1]],
                        [-nn[0], -nn[1]],
                        k,
                    )?);
                }
            }
            for f in Flank::BOTH {
                for q in &fillet_pts {
                    let (p, nn) = self.place(k, f, q.position, q.normal);
                    stress.push(self.tangential_stress_probe(p, nn, k)?);
                }
            }
        }
        let neq = self.system.equations();
        let cols = 2 * n;
        let mut rhs = vec![0.0; neq * cols];
        for f in Flank::BOTH {
            for (i, &r) in radius.iter().enumerate() {
                let (p, nn) = self.flank_point(0, f, r);
                let c = f.index() * n + i;
                self.add_point_load(p, [-nn[0], -nn[1]], 0, &mut rhs[c * neq..(c + 1) * neq])?;
            }
        }
        self.system.solve_in_place(&mut rhs, cols);
        let mut depth_compliance = Vec::with_capacity(cols * disp.len());
        let mut fillet_stress = Vec::with_capacity(cols * stress.len());
        for c in 0..cols {
            let sol = &rhs[c * neq..(c + 1) * neq];
            depth_compliance.extend(disp.iter().map(|p| p.eval(sol)));
            fillet_stress.extend(stress.iter().map(|p| p.eval(sol)));
        }
        let q0 = g.profile.involute_point(radius[0]);
        let (area, polar_area_moment) = self.mesh.mesh.area_moments();
        Ok(GearTables {
            gear: g.name.to_string(),
            teeth: g.teeth,
            internal: g.kind == GearKind::Internal,
            base_radius: g.base_radius,
            face_width,
            youngs_modulus: self.material.youngs_modulus,
            poissons_ratio: self.material.poissons_ratio,
            plane_strain: self.material.plane == element::Plane::Strain,
            depth: h,
            roll,
            radius,
            flank_angle0: q0.angle,
            fillet_t,
            fillet_position: fillet_pts.iter().map(|q| q.position).collect(),
            depth_compliance,
            fillet_stress,
            area,
            polar_area_moment,
            nodes: self.mesh.mesh.nodes.len(),
            elements: self.mesh.mesh.elements.len(),
            equations: neq,
            factor_nonzeros: self.system.factor_nonzeros(),
            worst_jacobian_ratio: self.mesh.quality.worst_jacobian_ratio,
        })
    }
}
