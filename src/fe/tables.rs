//! (in progress)
pub struct Tables;
pub struct GearTables;
pub enum Flank {
    Positive,
    Negative,
}
