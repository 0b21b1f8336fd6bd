//! Recording, replay and predicted-vs-measured comparison (DESIGN.md §5, issue 8).

pub mod compare;
