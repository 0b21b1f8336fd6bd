//! gearbox-twin: a real-time digital twin of a planetary gearbox.
//!
//! The pipeline is one-way (see `README.md` "Layout" and DESIGN.md §2):
//! `config → geometry → fe → compliance tables → model → outputs → twin → ros / record`.
//! Its stages are crates of the workspace, so that Cargo keeps the flow one way: the numerics
//! (`gearbox-core`), the generated messages (`gearbox-msgs`), bags (`gearbox-bag`), charts
//! (`gearbox-plot`) and the engine (`gearbox-engine`, here [`twin`]). This package holds what
//! uses them all: recording and replay, monitoring (compare, identify), the ROS 2 node and the
//! offline drivers; it re-exports the stages under their pipeline names.

pub use gearbox_bag as bag;
pub use gearbox_core::{config, contact, fe, files, geometry, manufacturing, model, signal, units};
pub use gearbox_engine as twin;
pub use gearbox_msgs as msgs;
pub use gearbox_plot as plot;

pub mod drivers;
pub mod monitor;
pub mod node;
pub mod record;
