//! Degrees of freedom, sparse assembly (pattern built once) and the sparse Cholesky solve.
//!
//! Every node has two displacement dofs. A dof is free, prescribed (a given value, zero for a
//! support) or tied to a rigid body: u = u_c + θ × (x − x_c), which is how a bore is made rigid
//! and attached to the bearing dofs (x_c, y_c, θ) of the dynamic model. A rigid body is either
//! held (its three dofs are zero: the influence tables are relative to the bearing centre) or
//! free (three extra equations).
//!
//! The stiffness matrix is stored as the upper triangle in compressed sparse columns; the pattern
//! is computed once from the mesh and the dof map, values are written in place by
//! [`System::assemble_into`], then factorised once (symbolic AMD analysis once, numeric once) and
//! solved for many right-hand sides.

use super::FeError;
use super::element::{self, PlaneMaterial};
use super::mesh::Mesh;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

/// What one displacement dof is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dof {
    Free,
    /// Prescribed displacement [m].
    Prescribed(f64),
    /// Tied to rigid body `body` (index into [`DofMap::bodies`]).
    Tied(usize),
}

/// A rigid body that tied dofs follow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Reference point (bearing centre) [m].
    pub centre: [f64; 2],
    /// Held: zero displacement and rotation. Free: three unknowns (x, y, θ).
    pub held: bool,
}

/// Node dofs → equations.
#[derive(Debug, Clone)]
pub struct DofMap {
    /// Two per node: [u_x, u_y].
    pub dofs: Vec<Dof>,
    pub bodies: Vec<RigidBody>,
}

impl DofMap {
    pub fn all_free(nodes: usize) -> DofMap {
        DofMap {
            dofs: vec![Dof::Free; 2 * nodes],
            bodies: Vec::new(),
        }
    }
}

/// Up to three (equation, coefficient) terms of one node dof.
type Terms = ([(u32, f64); 3], usize);

/// The assembled, factorised linear system K u = f of one body.
pub struct System {
    name: String,
    /// Equation terms of each node dof.
    terms: Vec<Terms>,
    /// Prescribed values of node dofs (NaN where not prescribed).
    prescribed: Vec<f64>,
    /// First equation of each free rigid body.
    body_eq: Vec<Option<u32>>,
    bodies: Vec<RigidBody>,
    n_eq: usize,
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    values: Vec<f64>,
    /// Right-hand side contribution of the prescribed dofs: −K_fp u_p.
    prescribed_load: Vec<f64>,
    symbolic: Option<SymbolicCholesky<u32>>,
    l_values: Vec<f64>,
    solve_buffer: MemBuffer,
    solve_columns: usize,
}

impl System {
    /// Builds the sparsity pattern for `mesh` under `map`. `name` names the body in errors.
    pub fn new(name: &str, mesh: &Mesh, map: &DofMap) -> Result<System, FeError> {
        let n_nodes = mesh.nodes.len();
        assert_eq!(map.dofs.len(), 2 * n_nodes, "one Dof per node direction");
        let mut n_eq: u32 = 0;
        let mut terms: Vec<Terms> = vec![([(0, 0.0); 3], 0); 2 * n_nodes];
        let mut prescribed = vec![f64::NAN; 2 * n_nodes];
        for (i, d) in map.dofs.iter().enumerate() {
            match d {
                Dof::Free => {
                    terms[i] = ([(n_eq, 1.0), (0, 0.0), (0, 0.0)], 1);
                    n_eq += 1;
                }
                Dof::Prescribed(v) => prescribed[i] = *v,
                Dof::Tied(_) => {}
            }
        }
        let mut body_eq = Vec::with_capacity(map.bodies.len());
        for b in &map.bodies {
            if b.held {
                body_eq.push(None);
            } else {
                body_eq.push(Some(n_eq));
                n_eq += 3;
            }
        }
        for (i, d) in map.dofs.iter().enumerate() {
            if let Dof::Tied(b) = *d {
                let body = map.bodies.get(b).ok_or_else(|| FeError::Input {
                    gear: name.to_string(),
                    message: format!("dof {i} is tied to rigid body {b}, which does not exist"),
                })?;
                if let Some(eq) = body_eq[b] {
                    let p = mesh.nodes[i / 2];
                    let (dx, dy) = (p[0] - body.centre[0], p[1] - body.centre[1]);
                    // u_x = u_cx − θ·dy, u_y = u_cy + θ·dx
                    terms[i] = if i % 2 == 0 {
                        ([(eq, 1.0), (eq + 2, -dy), (0, 0.0)], 2)
                    } else {
                        ([(eq + 1, 1.0), (eq + 2, dx), (0, 0.0)], 2)
                    };
                } else {
                    prescribed[i] = 0.0;
                }
            }
        }
        let n_eq = n_eq as usize;
        if n_eq == 0 {
            return Err(FeError::Input {
                gear: name.to_string(),
                message: "no free degree of freedom".into(),
            });
        }
        // Pattern: per column, the rows ≤ column that any element couples.
        let mut cols: Vec<Vec<u32>> = vec![Vec::new(); n_eq];
        let mut eqs: Vec<u32> = Vec::with_capacity(54);
        for el in &mesh.elements {
            eqs.clear();
            for &n in el {
                for dir in 0..2 {
                    let (t, len) = &terms[2 * n + dir];
                    eqs.extend(t[..*len].iter().map(|x| x.0));
                }
            }
            eqs.sort_unstable();
            eqs.dedup();
            for (a, &ea) in eqs.iter().enumerate() {
                for &eb in &eqs[a..] {
                    cols[eb as usize].push(ea);
                }
            }
        }
        let mut col_ptr = Vec::with_capacity(n_eq + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0u32);
        for (j, c) in cols.iter_mut().enumerate() {
            c.sort_unstable();
            c.dedup();
            if c.last() != Some(&(j as u32)) {
                // An equation no element touches (e.g. a body without tied nodes): singular.
                return Err(FeError::Singular {
                    gear: name.to_string(),
                    cause: format!("equation {j} is coupled to no element"),
                });
            }
            row_idx.extend_from_slice(c);
            col_ptr.push(row_idx.len() as u32);
            *c = Vec::new();
        }
        let nnz = row_idx.len();
        Ok(System {
            name: name.to_string(),
            terms,
            prescribed,
            body_eq,
            bodies: map.bodies.clone(),
            n_eq,
            col_ptr,
            row_idx,
            values: vec![0.0; nnz],
            prescribed_load: vec![0.0; n_eq],
            symbolic: None,
            l_values: Vec::new(),
            solve_buffer: MemBuffer::new(faer::dyn_stack::StackReq::empty()),
            solve_columns: 0,
        })
    }

    /// Number of equations.
    pub fn equations(&self) -> usize {
        self.n_eq
    }
    /// Non-zeros of the upper triangle of K.
    pub fn nonzeros(&self) -> usize {
        self.row_idx.len()
    }
    /// Non-zeros of the Cholesky factor (after [`System::factorize`]).
    pub fn factor_nonzeros(&self) -> usize {
        self.l_values.len()
    }

    fn slot(&self, row: u32, col: u32) -> usize {
        let (lo, hi) = (
            self.col_ptr[col as usize] as usize,
            self.col_ptr[col as usize + 1] as usize,
        );
        // The pattern contains every pair an element couples, so the search always succeeds.
        match self.row_idx[lo..hi].binary_search(&row) {
            Ok(k) => lo + k,
            Err(_) => unreachable!("pattern built from the same elements"),
        }
    }

    /// Assembles K (and the load of the prescribed dofs) into the system's own buffers.
    /// Errors name the body and the element whose Jacobian is not positive.
    pub fn assemble_into(&mut self, mesh: &Mesh, material: &PlaneMaterial) -> Result<(), FeError> {
        let d = material.d_matrix();
        self.values.fill(0.0);
        self.prescribed_load.fill(0.0);
        let mut ke = [0.0; 324];
        for (e, el) in mesh.elements.iter().enumerate() {
            let c = mesh.element_coords(e);
            if !element::stiffness_into(&c, &d, &mut ke) {
                return Err(FeError::DegenerateElement {
                    gear: self.name.clone(),
                    element: e,
                    ratio: -1.0,
                    limit: super::mesh::MIN_JACOBIAN_RATIO,
                    x_mm: c[4][0] * 1e3,
                    y_mm: c[4][1] * 1e3,
                });
            }
            for a in 0..18 {
                let da = 2 * el[a / 2] + a % 2;
                let (ta, la) = self.terms[da];
                for b in 0..18 {
                    let db = 2 * el[b / 2] + b % 2;
                    let k = ke[a * 18 + b];
                    if k == 0.0 {
                        continue;
                    }
                    let (tb, lb) = self.terms[db];
                    let pb = self.prescribed[db];
                    for &(ea, ca) in &ta[..la] {
                        if !pb.is_nan() && pb != 0.0 {
                            self.prescribed_load[ea as usize] -= ca * k * pb;
                        }
                        for &(eb, cb) in &tb[..lb] {
                            if ea <= eb {
                                let s = self.slot(ea, eb);
                                self.values[s] += ca * cb * k;
                            }
                        }
                    }
                }
            }
        }
        self.symbolic = None;
        Ok(())
    }

    /// Symbolic (AMD) and numeric Cholesky factorisation. A matrix that is not positive
    /// definite, or whose factor cannot reproduce a test solution, is reported as singular.
    pub fn factorize(&mut self) -> Result<(), FeError> {
        let n = self.n_eq;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Upper,
            SymmetricOrdering::Amd,
            // Supernodal: dense kernels on the fill of a 2D FE matrix (faster than simplicial
            // for these sizes, and far faster when this crate is built without optimisation,
            // because faer's generic simplicial loop is then compiled at our opt-level).
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(|e| FeError::Singular {
            gear: self.name.clone(),
            cause: format!("symbolic factorisation failed: {e:?}"),
        })?;
        self.l_values = vec![0.0; symbolic.len_val()];
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Spec::default());
        let mut buf = MemBuffer::new(req);
        let a = SparseColMatRef::new(sym, &self.values);
        symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                a,
                Side::Upper,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut buf),
                Spec::default(),
            )
            .map_err(|e| FeError::Singular {
                gear: self.name.clone(),
                cause: format!(
                    "the stiffness matrix is not positive definite ({e:?}): a rigid-body motion is not restrained"
                ),
            })?;
        self.symbolic = Some(symbolic);
        self.check_conditioning()
    }

    /// Round-off makes an exactly singular K factorise with a tiny positive pivot; a solve of
    /// K x = K·1 then departs from 1 by the null-space component. Catch it here.
    fn check_conditioning(&mut self) -> Result<(), FeError> {
        let n = self.n_eq;
        let x: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.5 * ((i * 7919) % 13) as f64)
            .collect();
        let mut b = vec![0.0; n];
        self.multiply_into(&x, &mut b);
        self.solve_in_place(&mut b, 1);
        let err = b
            .iter()
            .zip(&x)
            .map(|(a, c)| (a - c).abs())
            .fold(0.0, f64::max);
        // Well-posed gear meshes reproduce x to ~1e-9; a free rigid-body mode gives O(1) or worse.
        if err.is_nan() || err >= 1e-3 * 7.0 {
            return Err(FeError::Singular {
                gear: self.name.clone(),
                cause: format!(
                    "the stiffness matrix is numerically singular (test solve error {err:.2e}): a rigid-body motion is not restrained"
                ),
            });
        }
        Ok(())
    }

    /// y = K x (x, y in equation space).
    pub fn multiply_into(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for j in 0..self.n_eq {
            for k in self.col_ptr[j] as usize..self.col_ptr[j + 1] as usize {
                let i = self.row_idx[k] as usize;
                let v = self.values[k];
                y[i] += v * x[j];
                if i != j {
                    y[j] += v * x[i];
                }
            }
        }
    }

    /// Solves K X = B in place for `columns` right-hand sides stored column after column in
    /// `rhs` (length equations × columns). Panics if not factorised (a programming error).
    pub fn solve_in_place(&mut self, rhs: &mut [f64], columns: usize) {
        let symbolic = self
            .symbolic
            .as_ref()
            .expect("System::factorize must succeed before solve_in_place");
        let n = self.n_eq;
        if columns > self.solve_columns {
            self.solve_buffer =
                MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(columns, Par::Seq));
            self.solve_columns = columns;
        }
        let llt = LltRef::new(symbolic, &self.l_values);
        let mat = MatMut::from_column_major_slice_mut(rhs, n, columns);
        llt.solve_in_place_with_conj(
            Conj::No,
            mat,
            Par::Seq,
            MemStack::new(&mut self.solve_buffer),
        );
    }

    /// Adds nodal force `f` [N per unit thickness] on node dof `dof` to the equation-space
    /// load vector `load` (forces on prescribed dofs are reactions and are dropped).
    pub fn add_nodal_force(&self, dof: usize, f: f64, load: &mut [f64]) {
        let (t, len) = self.terms[dof];
        for &(eq, c) in &t[..len] {
            load[eq as usize] += c * f;
        }
    }

    /// (equation, coefficient) terms of node dof `dof` (empty for a prescribed dof).
    pub fn dof_terms(&self, dof: usize) -> &[(u32, f64)] {
        let (t, len) = &self.terms[dof];
        &t[..*len]
    }

    /// The load caused by the prescribed displacements, to be added to the right-hand side.
    pub fn prescribed_load(&self) -> &[f64] {
        &self.prescribed_load
    }

    /// Node dof displacements [m] from an equation-space solution.
    pub fn expand_into(&self, solution: &[f64], nodal: &mut [[f64; 2]]) {
        for (node, u) in nodal.iter_mut().enumerate() {
            for (dir, ud) in u.iter_mut().enumerate() {
                let i = 2 * node + dir;
                let p = self.prescribed[i];
                *ud = if p.is_nan() {
                    let (t, len) = self.terms[i];
                    t[..len]
                        .iter()
                        .map(|&(eq, c)| c * solution[eq as usize])
                        .sum()
                } else {
                    p
                };
            }
        }
    }

    /// Equation index of the first of the three dofs (x, y, θ) of a free rigid body.
    pub fn body_equation(&self, body: usize) -> Option<usize> {
        self.body_eq
            .get(body)
            .copied()
            .flatten()
            .map(|e| e as usize)
    }

    pub fn bodies(&self) -> &[RigidBody] {
        &self.bodies
    }
}
