//! Contact between tooth pairs: rigid separation from the true geometry, hybrid compliance,
//! and the linear complementarity problem for the contact loads (DESIGN.md §3).

pub mod lcp;

pub use lcp::{LcpReport, LcpSolver, LcpStatus};
