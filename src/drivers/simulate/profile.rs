//! `simulate`'s inputs beyond the configuration: the scripted operating point
//! ([`OperatingProfile`], `--profile`) and `--start-time` ([`parse_start_time`]).

use crate::model::StepInput;
use std::path::Path;

/// A scripted operating point: (time [s], sun speed [rad/s], sun torque [N·m]) points from
/// model time 0, linearly interpolated, the first held before and the last after. A step is
/// two points at the same time.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingProfile {
    points: Vec<[f64; 3]>,
}

/// Columns of a profile CSV file.
pub const PROFILE_HEADER: &str = "time_s,sun_speed_rad_s,sun_torque_N_m";

impl OperatingProfile {
    /// Checks the points: at least one; finite; times ≥ 0 and non-decreasing; speed and torque
    /// within the node's input limits ([`crate::twin::input::InputLimits::default`]: speed in
    /// [0, 1000] rad/s, torque of either sign within ±[`crate::config::MAX_INPUT_TORQUE`],
    /// negative: braking, on the coast flanks), checked by the node's own function.
    pub fn new(points: Vec<[f64; 3]>) -> Result<OperatingProfile, String> {
        if points.is_empty() {
            return Err("the profile has no points; valid is at least one row".into());
        }
        let names = ["time_s", "sun_speed_rad_s", "sun_torque_N_m"];
        for (k, p) in points.iter().enumerate() {
            for (v, name) in p.iter().zip(names) {
                if !v.is_finite() {
                    return Err(format!(
                        "point {}: `{name}` = {v}: valid is a finite value",
                        k + 1
                    ));
                }
            }
            if p[0] < 0.0 || (k > 0 && p[0] < points[k - 1][0]) {
                return Err(format!(
                    "point {}: `time_s` = {}: valid is ≥ 0 and ≥ the previous point's time",
                    k + 1,
                    p[0]
                ));
            }
            // The node's own input limits (the defaults of its `limits.*` parameters), checked
            // by the node's own function: a profile reaches the model only with what a live
            // operating_point could (issue 20, item 7).
            let op = crate::msgs::OperatingPoint {
                input_speed: p[1],
                input_torque: p[2],
                ..Default::default()
            };
            let limits = crate::twin::input::InputLimits::default();
            if let Err(e) = crate::twin::input::validate_operating_point(&op, &limits) {
                let (column, value) = if e.field == "input_speed" {
                    ("sun_speed_rad_s", p[1])
                } else {
                    ("sun_torque_N_m", p[2])
                };
                return Err(format!(
                    "point {}: `{column}` = {value}: valid range is {}",
                    k + 1,
                    e.range
                ));
            }
        }
        Ok(OperatingProfile { points })
    }

    /// Reads a CSV file with the header [`PROFILE_HEADER`] (`#` starts a comment line).
    pub fn from_csv(path: &Path) -> Result<OperatingProfile, String> {
        let text = crate::files::read_text(path, crate::files::MAX_PROFILE_FILE_BYTES)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let at = |line: usize, what: String| format!("{}:{line}: {what}", path.display());
        let mut rows = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        match rows.next() {
            Some((_, h)) if h.replace(' ', "") == PROFILE_HEADER => {}
            Some((line, h)) => {
                return Err(at(
                    line,
                    format!("header `{h}`: expected `{PROFILE_HEADER}`"),
                ));
            }
            None => return Err(at(1, "empty file: expected a header and rows".into())),
        }
        let mut points = Vec::new();
        for (line, l) in rows {
            let values: Vec<&str> = l.split(',').map(str::trim).collect();
            if values.len() != 3 {
                return Err(at(line, format!("{} columns: expected 3", values.len())));
            }
            let mut p = [0.0; 3];
            for (k, v) in values.iter().enumerate() {
                p[k] = v
                    .parse()
                    .map_err(|_| at(line, format!("`{v}` is not a number")))?;
            }
            points.push(p);
        }
        OperatingProfile::new(points).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The operating point at model time `t`.
    pub fn at(&self, t: f64) -> StepInput {
        let p = &self.points;
        let k = p.partition_point(|q| q[0] <= t);
        let [speed, torque] = if k == 0 {
            [p[0][1], p[0][2]]
        } else if k == p.len() {
            [p[k - 1][1], p[k - 1][2]]
        } else {
            let (a, b) = (p[k - 1], p[k]);
            let w = (t - a[0]) / (b[0] - a[0]);
            [a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])]
        };
        StepInput {
            sun_speed: speed,
            sun_torque: torque,
        }
    }

    /// Time of the last point [s].
    pub fn end(&self) -> f64 {
        self.points[self.points.len() - 1][0]
    }
}

/// `simulate --start-time`: a UTC time as RFC 3339 with `Z` (`2026-12-18T00:00:00Z`,
/// fractional seconds to the ns allowed) or seconds since the Unix epoch (`1797552000.5`), as
/// ns since the epoch, from 1970 to 2262 (what a ROS stamp of signed 64-bit ns holds).
pub fn parse_start_time(text: &str) -> Result<i64, String> {
    let range = "valid: a UTC time as RFC 3339 (e.g. 2026-12-18T00:00:00Z) or seconds since \
                 the Unix epoch, from 1970-01-01T00:00:00Z to 2262-04-11T23:47:16Z";
    let bad = || format!("--start-time `{text}`: {range}");
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    // Whole seconds and the digits of the fraction, in integers: f64 would round the ns.
    let (whole, frac) = if let Some(t) = text.strip_suffix('Z') {
        let (date, time) = t.split_once('T').ok_or_else(bad)?;
        let num = |s: &str, n: usize| -> Result<i64, String> {
            if s.len() != n || !digits(s) {
                return Err(bad());
            }
            s.parse::<i64>().map_err(|_| bad())
        };
        let d: Vec<&str> = date.split('-').collect();
        let [y, mo, da] = d[..] else {
            return Err(bad());
        };
        let (y, mo, da) = (num(y, 4)?, num(mo, 2)?, num(da, 2)?);
        let (hms, frac) = time.split_once('.').unwrap_or((time, ""));
        let h: Vec<&str> = hms.split(':').collect();
        let [hh, mi, ss] = h[..] else {
            return Err(bad());
        };
        let (hh, mi, ss) = (num(hh, 2)?, num(mi, 2)?, num(ss, 2)?);
        let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
        let days_in = [
            31,
            if leap { 29 } else { 28 },
            31,
            30,
            31,
            30,
            31,
            31,
            30,
            31,
            30,
            31,
        ];
        if !(1..=12).contains(&mo)
            || da < 1
            || da > days_in[(mo - 1) as usize]
            || hh > 23
            || mi > 59
            || ss > 59
        {
            return Err(bad());
        }
        // Days from 1970-01-01 of the proleptic Gregorian date (H. Hinnant's days_from_civil).
        let (yy, mm) = if mo <= 2 {
            (y - 1, mo + 9)
        } else {
            (y, mo - 3)
        };
        let era = yy.div_euclid(400);
        let yoe = yy - era * 400;
        let doy = (153 * mm + 2) / 5 + da - 1;
        let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
        let days = era * 146_097 + doe - 719_468;
        (days * 86_400 + hh * 3600 + mi * 60 + ss, frac)
    } else {
        let (whole, frac) = text.split_once('.').unwrap_or((text, ""));
        if !digits(whole) {
            return Err(bad());
        }
        (whole.parse::<i64>().map_err(|_| bad())?, frac)
    };
    if !(frac.is_empty() || digits(frac)) || frac.len() > 9 {
        return Err(bad());
    }
    let frac_ns = format!("{frac:0<9}").parse::<i64>().map_err(|_| bad())?;
    whole
        .checked_mul(1_000_000_000)
        .and_then(|ns| ns.checked_add(frac_ns))
        .filter(|&ns| ns >= 0)
        .ok_or_else(bad)
}

#[cfg(test)]
mod start_time_tests {
    use super::parse_start_time;

    /// Reference: `date -u -d 2026-12-18T00:00:00Z +%s` = 1797552000 (GNU date), and the
    /// epoch itself; a leap day, fractional seconds, and what is refused.
    #[test]
    fn parses_rfc3339_utc_and_epoch_seconds() {
        assert_eq!(parse_start_time("1970-01-01T00:00:00Z"), Ok(0));
        assert_eq!(
            parse_start_time("2026-12-18T00:00:00Z"),
            Ok(1_797_552_000_000_000_000)
        );
        assert_eq!(
            parse_start_time("1797552000"),
            Ok(1_797_552_000_000_000_000)
        );
        // 2024-02-29T12:30:15.25Z: `date -u -d 2024-02-29T12:30:15Z +%s` = 1709209815.
        assert_eq!(
            parse_start_time("2024-02-29T12:30:15.25Z"),
            Ok(1_709_209_815_250_000_000)
        );
        for bad in [
            "2025-02-29T00:00:00Z",
            "2026-12-18T00:00:00",
            "2026-12-18 00:00:00Z",
            "2026-13-01T00:00:00Z",
            "2026-12-18T24:00:00Z",
            "-1",
            "1e300",
            "9223372037",
            "1.0000000001",
            "NaN",
            "yesterday",
        ] {
            let e = parse_start_time(bad).unwrap_err();
            assert!(
                e.contains("--start-time") && e.contains("RFC 3339"),
                "{bad}: {e}"
            );
        }
    }
}
