//! The offline drivers: they run the model or the twin over a whole case and write what they
//! found (`simulate` a run, `replay` a bag through the twin, `study` the paper's parametric
//! study, `verify` the accuracy budget, `modes` the modal analysis).

pub mod modes;
pub mod replay;
pub mod simulate;
pub mod study;
pub mod verify;
