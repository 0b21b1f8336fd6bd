//! Two-dimensional finite elements of the gear bodies and their influence tables
//! (DESIGN.md §2–§3, issue 3).
//!
//! - [`element`]: the isoparametric 9-node quadrilateral, plane strain (default) or stress.
//! - [`mesh`], [`system`]: mesh, dof map with supports and rigid ties, sparse assembly with a
//!   pattern built once, faer sparse Cholesky (symbolic once, numeric once, many RHS).
//! - [`mesher`]: a whole gear body from the geometry's tooth profile (one tooth sector
//!   template rotated around the gear, so every tooth is meshed identically).
//! - [`halfplane`]: Flamant, Weber–Banaschek and Hertz closed forms for the near-contact part.
//! - [`tables`]: flank compliance and fillet-stress influence tables, the API the contact and
//!   model modules call; [`cache`]: their disk cache.
//! - [`iso6336`]: the ISO 6336 reference values the tables are validated against.
//!
//! Units: SI throughout (m, N, Pa). 2D quantities are per unit thickness unless stated.

pub mod cache;
pub mod element;
pub mod halfplane;
pub mod iso6336;
pub mod key;
pub mod mesh;
pub mod mesher;
pub mod report;
pub mod svg;
pub mod system;
pub mod tables;

pub use element::{Plane, PlaneMaterial};
pub use mesh::Mesh;
pub use system::{Dof, DofMap, RigidBody, System};
pub use tables::{Flank, GearTables, Tables};

/// Why a finite-element computation failed. Every variant names the body (gear) and the cause.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeError {
    #[error(
        "{gear}: degenerate element {element} at ({x_mm:.3}, {y_mm:.3}) mm: Jacobian ratio {ratio:.3} is below {limit} (refine or coarsen `fe` mesh density so the elements can follow the profile)"
    )]
    DegenerateElement {
        gear: String,
        element: usize,
        ratio: f64,
        limit: f64,
        x_mm: f64,
        y_mm: f64,
    },
    #[error("{gear}: the tooth profile self-intersects: {detail}")]
    SelfIntersectingProfile { gear: String, detail: String },
    #[error("{gear}: singular system: {cause}")]
    Singular { gear: String, cause: String },
    #[error("{gear}: {message}")]
    Input { gear: String, message: String },
    #[error("fe cache {path}: {message}")]
    Cache { path: String, message: String },
}
