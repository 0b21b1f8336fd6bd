//! Condition monitoring: what the measured loads say against the twin's predictions —
//! `compare` (how far apart, against thresholds) and `identify` (which manufacturing errors
//! explain them). The live residuals are the engine's (`twin::residuals`).

pub mod compare;
pub mod identify;
