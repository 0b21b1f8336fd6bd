//! Conversions of the generated `builtin_interfaces` types: nanoseconds, seconds, ros2-client.
//!
//! The wire form is whole seconds (i32) plus a nanosecond part in [0, 1e9), also for negative
//! values (-1.7 s is {-2, 0.3e9}); conversions saturate at the i32 range of seconds, as
//! ros2-client does, instead of wrapping.

use super::builtin_interfaces::{Duration, Time};

const NANOS_PER_SEC: i64 = 1_000_000_000;

fn split_nanos(nanos: i64) -> (i32, u32) {
    let sec = nanos.div_euclid(NANOS_PER_SEC);
    let nanosec = nanos.rem_euclid(NANOS_PER_SEC) as u32;
    if sec > i32::MAX as i64 {
        (i32::MAX, 999_999_999)
    } else if sec < i32::MIN as i64 {
        (i32::MIN, 0)
    } else {
        (sec as i32, nanosec)
    }
}

fn join_nanos(sec: i32, nanosec: u32) -> i64 {
    sec as i64 * NANOS_PER_SEC + nanosec as i64
}

fn nanos_from_secs_f64(secs: f64) -> i64 {
    // `as` saturates and maps NaN to 0: the documented behaviour here.
    (secs * 1e9).round() as i64
}

/// The same four conversions for `Time` (after the clock's epoch) and `Duration` (a span):
/// one wire form, two meanings.
macro_rules! nanosecond_conversions {
    ($ty:ident, $what:literal) => {
        impl $ty {
            #[doc = concat!("The ", $what, " of `nanos` nanoseconds.")]
            pub fn from_nanos(nanos: i64) -> Self {
                let (sec, nanosec) = split_nanos(nanos);
                Self { sec, nanosec }
            }

            #[doc = concat!("The ", $what, " in nanoseconds.")]
            pub fn to_nanos(&self) -> i64 {
                join_nanos(self.sec, self.nanosec)
            }

            #[doc = concat!("The ", $what, " of `secs` seconds, rounded to the nanosecond (NaN gives 0).")]
            pub fn from_secs_f64(secs: f64) -> Self {
                Self::from_nanos(nanos_from_secs_f64(secs))
            }

            #[doc = concat!("The ", $what, " in seconds.")]
            pub fn as_secs_f64(&self) -> f64 {
                self.sec as f64 + self.nanosec as f64 * 1e-9
            }
        }
    };
}

nanosecond_conversions!(Time, "time after the clock's epoch");
nanosecond_conversions!(Duration, "span");

impl Duration {
    /// The largest span (`from_secs_f64(f64::INFINITY)` saturates to it): what a message gives
    /// for "never" (e.g. TwinStatus.input_age before any input).
    pub const MAX: Duration = Duration {
        sec: i32::MAX,
        nanosec: 999_999_999,
    };
}

impl From<ros2_client::builtin_interfaces::Time> for Time {
    fn from(t: ros2_client::builtin_interfaces::Time) -> Self {
        Self::from_nanos(t.to_nanos())
    }
}

impl From<Time> for ros2_client::builtin_interfaces::Time {
    fn from(t: Time) -> Self {
        ros2_client::builtin_interfaces::Time::from_nanos(t.to_nanos())
    }
}

impl From<ros2_client::ROSTime> for Time {
    fn from(t: ros2_client::ROSTime) -> Self {
        Self::from_nanos(t.to_nanos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_times_keep_a_positive_nanosecond_part() {
        // The builtin_interfaces/Time definition: -1.7 s is {sec: -2, nanosec: 3e8}.
        let t = Time::from_secs_f64(-1.7);
        assert_eq!((t.sec, t.nanosec), (-2, 300_000_000));
        assert_eq!(t.to_nanos(), -1_700_000_000);
        let t = Time::from_nanos(1_700_000_000);
        assert_eq!((t.sec, t.nanosec), (1, 700_000_000));
    }

    #[test]
    fn out_of_range_seconds_saturate() {
        assert_eq!(Duration::from_secs_f64(f64::INFINITY), Duration::MAX);
        let t = Time::from_nanos(i64::MAX);
        assert_eq!((t.sec, t.nanosec), (i32::MAX, 999_999_999));
        let d = Duration::from_nanos(i64::MIN);
        assert_eq!((d.sec, d.nanosec), (i32::MIN, 0));
    }

    #[test]
    fn converts_to_and_from_ros2_client_time() {
        let ours = Time::from_nanos(1_234_567_890_123);
        let theirs: ros2_client::builtin_interfaces::Time = ours.clone().into();
        assert_eq!(theirs.to_nanos(), 1_234_567_890_123);
        assert_eq!(Time::from(theirs), ours);
    }
}
