//! The embedded operating profile of `run --demo`: the OH-58's rated point reached by a ramp,
//! so that a newcomer sees the twin work with no other publisher.
//! Speed and torque both ramp from rest (the model is bounded at light load since its contact
//! loads act implicitly with α = −0.2: tests/model_stays_bounded_at_light_load.rs).

/// Rated input speed: 1620 rpm [rad/s].
pub const RATED_SPEED: f64 = 1620.0 * std::f64::consts::PI / 30.0;
/// Rated input torque [N·m].
pub const RATED_TORQUE: f64 = 1412.0;
/// Duration of the ramp from rest to the rated point [s].
pub const RAMP_TIME: f64 = 2.0;
/// Interval between the profile's operating points [s] (200 Hz). The node holds each point
/// until the next (its default `input_mode`), so that a recording of the demo replays to the
/// same windows (docs/record.md); at 200 Hz the ramp's steps are 0.4 rad/s and 3.5 N·m.
pub const PERIOD: f64 = 0.005;

/// Torque at the start of the ramp [N·m].
pub const START_TORQUE: f64 = 0.0;

/// The operating point of the profile `t` seconds after its start: linear ramps of the speed
/// from rest and of the torque from [`START_TORQUE`] to the rated point over [`RAMP_TIME`],
/// then constant.
pub fn operating_point(t: f64) -> (f64, f64) {
    let f = (t / RAMP_TIME).clamp(0.0, 1.0);
    (
        f * RATED_SPEED,
        START_TORQUE + f * (RATED_TORQUE - START_TORQUE),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_to_the_rated_point_and_holds() {
        assert_eq!(operating_point(-1.0), (0.0, 0.0));
        let (w, m) = operating_point(1.0);
        assert!((w - RATED_SPEED / 2.0).abs() < 1e-12 && (m - 706.0).abs() < 1e-12);
        assert_eq!(operating_point(RAMP_TIME), (RATED_SPEED, RATED_TORQUE));
        assert_eq!(operating_point(100.0), (RATED_SPEED, RATED_TORQUE));
        assert!((RATED_SPEED - 169.646).abs() < 1e-3);
    }
}
