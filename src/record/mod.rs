//! Recording, replay and comparison (DESIGN.md §2 `record`, §5), on top of the bag layer
//! ([`crate::bag`]: MCAP in rosbag2 directories):
//! - [`recorder`]: the twin's topic set written into a bag (inputs as received, every window's
//!   outputs), shared by `run --record`, `simulate --out` and `replay`;
//! - [`replay`]: a bag's inputs fed through the same engine and model as fast as possible,
//!   deterministically, predictions written as a bag;
//! - [`sensor`]: synthetic measured bearing loads from a reference run (a load-sensor model);
//! - [`compare`]: predicted against measured bearing loads (RMSE, normalised RMSE, peak error,
//!   correlation, lag), thresholds, reports.

pub mod inputs;
pub mod recorder;
pub mod sensor;

/// Checks an option of a command: `Ok` when `value` is finite and `ok`; else the message
/// `--name = value: valid range is range`.
pub fn check_option(name: &str, value: f64, ok: bool, range: &str) -> Result<(), String> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(format!("--{name} = {value}: valid range is {range}"))
    }
}
