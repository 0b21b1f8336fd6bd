//! gearbox-twin: a real-time digital twin of a planetary gearbox.
//!
//! The pipeline is one-way (see `README.md` and DESIGN.md §2):
//! `config → geometry → fe → compliance tables → model → outputs → twin → ros / record`.

pub mod bag;
pub mod config;
pub mod contact;
pub mod errors;
pub mod fe;
pub mod files;
pub mod geometry;
pub mod identify;
pub mod model;
pub mod modes;
pub mod msgs;
pub mod node;
pub mod plot;
pub mod record;
pub mod simulate;
pub mod study;
pub mod twin;
pub mod units;
pub mod verify;
