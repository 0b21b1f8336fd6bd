//! Contact between tooth pairs: rigid separation from the true geometry, hybrid compliance,
//! and the linear complementarity problem for the contact loads (DESIGN.md §3).

pub mod lcp;
pub mod separation;

pub use lcp::{LcpReport, LcpSolver, LcpStatus};
pub use separation::{Flanks, MeshPose, PairSeparation, Side, mesh_pairs};
