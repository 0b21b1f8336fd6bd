//! A 2D mesh of Q9 elements, element quality and point location.

use super::FeError;
use super::element;

/// Nodes and 9-node elements (local numbering: see [`element`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Node positions [m].
    pub nodes: Vec<[f64; 2]>,
    pub elements: Vec<[usize; 9]>,
}

/// Quality summary of a mesh.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Quality {
    /// Smallest ratio min det J / max det J over the 3×3 Gauss points of one element.
    pub worst_jacobian_ratio: f64,
    /// Element where it occurs.
    pub worst_element: usize,
}

/// Below this Jacobian ratio an element is treated as degenerate: its stiffness is
/// dominated by mapping error rather than by the physics.
pub const MIN_JACOBIAN_RATIO: f64 = 0.05;

impl Mesh {
    pub fn element_coords(&self, e: usize) -> [[f64; 2]; 9] {
        let mut c = [[0.0; 2]; 9];
        for (i, &n) in self.elements[e].iter().enumerate() {
            c[i] = self.nodes[n];
        }
        c
    }

    /// Area [m²] and polar second moment of area about the origin ∫ r² dA [m⁴] of the mesh
    /// (3×3 Gauss, exact for the Q9 geometry up to the quadrature of r²·det J).
    pub fn area_moments(&self) -> (f64, f64) {
        let (mut area, mut polar) = (0.0, 0.0);
        for e in 0..self.elements.len() {
            let c = self.element_coords(e);
            for &(xi, wx) in &element::GAUSS3 {
                for &(eta, wy) in &element::GAUSS3 {
                    let d = element::jacobian_det(&c, xi, eta) * wx * wy;
                    let p = element::map(&c, xi, eta);
                    area += d;
                    polar += d * (p[0] * p[0] + p[1] * p[1]);
                }
            }
        }
        (area, polar)
    }

    /// Worst element by Jacobian ratio (1 for a parallelogram).
    pub fn quality(&self) -> Quality {
        let mut worst = Quality {
            worst_jacobian_ratio: f64::INFINITY,
            worst_element: 0,
        };
        for e in 0..self.elements.len() {
            let c = self.element_coords(e);
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            // Gauss points and the nine nodes: a fold can hide between Gauss points.
            for xi in [-1.0, -0.7746, 0.0, 0.7746, 1.0] {
                for eta in [-1.0, -0.7746, 0.0, 0.7746, 1.0] {
                    let d = element::jacobian_det(&c, xi, eta);
                    lo = lo.min(d);
                    hi = hi.max(d);
                }
            }
            let ratio = if hi > 0.0 { lo / hi } else { -1.0 };
            if ratio < worst.worst_jacobian_ratio {
                worst = Quality {
                    worst_jacobian_ratio: ratio,
                    worst_element: e,
                };
            }
        }
        worst
    }

    /// Fails with [`FeError::DegenerateElement`] if any element is folded or too distorted.
    pub fn check(&self, gear: &str) -> Result<Quality, FeError> {
        let q = self.quality();
        if q.worst_jacobian_ratio.is_nan() || q.worst_jacobian_ratio < MIN_JACOBIAN_RATIO {
            let c = self.element_coords(q.worst_element);
            return Err(FeError::DegenerateElement {
                gear: gear.to_string(),
                element: q.worst_element,
                ratio: q.worst_jacobian_ratio,
                limit: MIN_JACOBIAN_RATIO,
                x_mm: c[4][0] * 1e3,
                y_mm: c[4][1] * 1e3,
            });
        }
        Ok(q)
    }

    /// Every element that contains `p` (to within `slack` [m] of the nearest one), with local
    /// coordinates: a point on an element edge or node belongs to several, and quantities that
    /// are discontinuous between elements (stresses) are averaged over them.
    pub fn locate_all(
        &self,
        p: [f64; 2],
        candidates: &[usize],
        slack: f64,
    ) -> Vec<(usize, f64, f64)> {
        let mut found: Vec<(usize, f64, f64, f64)> = Vec::new();
        for &e in candidates {
            if let Some((xc, ec, dist)) = self.clamped_local(e, p) {
                found.push((e, xc, ec, dist));
            }
        }
        let best = found.iter().map(|f| f.3).fold(f64::INFINITY, f64::min);
        found
            .into_iter()
            .filter(|f| f.3 <= best + slack)
            .map(|f| (f.0, f.1, f.2))
            .collect()
    }

    /// Local coordinates of `p` in element `e`, clamped to the element, and the distance from
    /// `p` to the clamped point; `None` when `p` is outside the element's padded bounding box
    /// or the inverse map fails.
    fn clamped_local(&self, e: usize, p: [f64; 2]) -> Option<(f64, f64, f64)> {
        let c = self.element_coords(e);
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for q in &c {
            x0 = x0.min(q[0]);
            x1 = x1.max(q[0]);
            y0 = y0.min(q[1]);
            y1 = y1.max(q[1]);
        }
        let pad = 1e-9 + 0.05 * (x1 - x0).max(y1 - y0);
        if p[0] < x0 - pad || p[0] > x1 + pad || p[1] < y0 - pad || p[1] > y1 + pad {
            return None;
        }
        let (xi, eta) = element::inverse_map(&c, p, 2e-2)?;
        let (xc, ec) = (xi.clamp(-1.0, 1.0), eta.clamp(-1.0, 1.0));
        let q = element::map(&c, xc, ec);
        Some((xc, ec, (q[0] - p[0]).hypot(q[1] - p[1])))
    }

    /// Element containing `p` and its local coordinates. `candidates` restricts the search
    /// (e.g. to the elements of a few tooth sectors); the bounding box filters cheaply.
    pub fn locate(&self, p: [f64; 2], candidates: &[usize]) -> Option<(usize, f64, f64)> {
        let mut best: Option<(usize, f64, f64, f64)> = None;
        for &e in candidates {
            if let Some((xc, ec, dist)) = self.clamped_local(e, p) {
                // A point on a curved boundary may lie just outside the quadratic edge; the
                // element whose clamped local point is nearest to it is the one it belongs to.
                if best.is_none_or(|b| dist < b.3) {
                    best = Some((e, xc, ec, dist));
                }
            }
        }
        best.map(|b| (b.0, b.1, b.2))
    }
}

impl Mesh {
    /// Appends a structured block of Q9 elements from a grid of points with `ni` × `nj`
    /// points (both odd: 2·elements + 1), stored row after row (`i` fastest). `node_ids`
    /// gives, for each grid point, an existing node to reuse (`Some`) or `None` for a new one;
    /// returns the node id of every grid point.
    pub fn add_grid(
        &mut self,
        points: &[[f64; 2]],
        ni: usize,
        nj: usize,
        node_ids: &[Option<usize>],
    ) -> Vec<usize> {
        debug_assert!(ni % 2 == 1 && nj % 2 == 1 && points.len() == ni * nj);
        let ids: Vec<usize> = points
            .iter()
            .zip(node_ids)
            .map(|(p, id)| {
                id.unwrap_or_else(|| {
                    self.nodes.push(*p);
                    self.nodes.len() - 1
                })
            })
            .collect();
        for ej in 0..(nj - 1) / 2 {
            for ei in 0..(ni - 1) / 2 {
                let mut el = [0usize; 9];
                for b in 0..3 {
                    for a in 0..3 {
                        el[3 * b + a] = ids[(2 * ej + b) * ni + 2 * ei + a];
                    }
                }
                self.elements.push(el);
            }
        }
        ids
    }

    /// A structured mesh of the image of the unit square under `f`, with `nx` × `ny` elements.
    pub fn mapped(nx: usize, ny: usize, f: impl Fn(f64, f64) -> [f64; 2]) -> Mesh {
        let (ni, nj) = (2 * nx + 1, 2 * ny + 1);
        let mut pts = Vec::with_capacity(ni * nj);
        for j in 0..nj {
            for i in 0..ni {
                pts.push(f(i as f64 / (ni - 1) as f64, j as f64 / (nj - 1) as f64));
            }
        }
        let mut m = Mesh::default();
        m.add_grid(&pts, ni, nj, &vec![None; ni * nj]);
        m
    }
}
