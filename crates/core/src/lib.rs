//! The numerics of gearbox-twin, without DDS, MCAP, a command line or plotting: the stages
//! `config → geometry → fe → compliance tables → model` of the one-way pipeline (README
//! "Layout", DESIGN.md §2), the manufacturing errors the model carries, units, and the signal statistics the
//! later stages share.

pub mod config;
pub mod contact;
pub mod fe;
pub mod files;
pub mod geometry;
pub mod manufacturing;
pub mod model;
pub mod signal;
pub mod units;
