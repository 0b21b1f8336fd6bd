//! The parameter registry: one entry per parameter ([`SPECS`]), from which the node's
//! declarations, the descriptors, get, set and check and the params file reading all come.
//! Each entry holds the name, what it does and its unit, its range (the configuration's own
//! constants where the configuration has the quantity: one range per quantity) and the range in
//! words, the part of the engine a change affects (read-only: read at start), and typed
//! accessors of its field in [`ParamSet`].
//!
//! Here: the entry's types and their get/set; the table itself is in `specs`.

use super::{ParamChange, ParamError, ParamKind, ParamSet, ParamValue};

mod specs;

pub use specs::SPECS;

/// A gear whose teeth bound a tooth-run parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gear {
    Sun,
    Ring,
}

/// The valid range of a parameter's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// No numeric range (strings and booleans; a string's valid values are its `constraints`).
    None,
    /// `[from, to]`, both ends included (for a per-planet list: of each entry).
    Closed(f64, f64),
    /// A tooth of the gear: `0 <= value < teeth` (checked with the tooth run it starts).
    Tooth(Gear),
    /// A number of teeth of the gear: `0 <= value <= teeth` (checked with its tooth run).
    TeethCount(Gear),
}

/// Where a parameter's value lives in a [`ParamSet`]: typed accessors of its field, so that a
/// value of another type cannot reach it.
#[derive(Debug, Clone, Copy)]
pub enum Access {
    Double(fn(&ParamSet) -> &f64, fn(&mut ParamSet) -> &mut f64),
    /// An integer ≥ 0 (a tooth index or count).
    Count(fn(&ParamSet) -> &usize, fn(&mut ParamSet) -> &mut usize),
    /// One value per planet, planet 1 first, at most one per planet.
    PerPlanet(
        fn(&ParamSet) -> &Vec<f64>,
        fn(&mut ParamSet) -> &mut Vec<f64>,
    ),
    /// A string: its value, and the setter, which refuses (`false`, nothing set) a value
    /// outside the parameter's `constraints`.
    Text(fn(&ParamSet) -> &str, fn(&mut ParamSet, &str) -> bool),
    Bool(fn(&ParamSet) -> &bool, fn(&mut ParamSet) -> &mut bool),
}

/// One parameter: the one entry every use of it is made from.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    pub name: &'static str,
    /// What it does and its unit.
    pub description: &'static str,
    pub range: Range,
    /// The range in words (also for strings), as errors and descriptors state it.
    pub constraints: &'static str,
    /// What a change affects; [`ParamChange::Startup`]: read-only.
    pub change: ParamChange,
    pub access: Access,
}

impl ParamSpec {
    /// The parameter's type.
    pub const fn kind(&self) -> ParamKind {
        match self.access {
            Access::Double(..) => ParamKind::Double,
            Access::Count(..) => ParamKind::Integer,
            Access::PerPlanet(..) => ParamKind::DoubleArray,
            Access::Text(..) => ParamKind::String,
            Access::Bool(..) => ParamKind::Bool,
        }
    }

    /// Set only at start (params file, `-p`); the parameter services refuse to change it.
    pub const fn read_only(&self) -> bool {
        matches!(self.change, ParamChange::Startup)
    }

    /// Its value in `p`.
    pub fn get(&self, p: &ParamSet) -> ParamValue {
        match self.access {
            Access::Double(get, _) => ParamValue::Double(*get(p)),
            Access::Count(get, _) => {
                ParamValue::Integer(i64::try_from(*get(p)).unwrap_or(i64::MAX))
            }
            Access::PerPlanet(get, _) => ParamValue::DoubleArray(get(p).clone()),
            Access::Text(get, _) => ParamValue::String(get(p).to_string()),
            Access::Bool(get, _) => ParamValue::Bool(*get(p)),
        }
    }

    /// Sets its field of `p` to `value` after checking the type and this parameter's own range
    /// (what depends on other parameters, the error set as a whole, is [`ParamSet::apply`]'s);
    /// on error `p` is unchanged.
    pub(super) fn set(&self, p: &mut ParamSet, value: &ParamValue) -> Result<(), ParamError> {
        let refused = |name: String, v: String, range: &str| ParamError::OutOfRange {
            name,
            value: v,
            range: range.into(),
        };
        let out_of_range = |v: String| refused(self.name.into(), v, self.constraints);
        let in_range = |v: f64| match self.range {
            Range::None => true,
            Range::Closed(lo, hi) => v.is_finite() && v >= lo && v <= hi,
            Range::Tooth(_) | Range::TeethCount(_) => v >= 0.0,
        };
        match (self.access, value) {
            (Access::Double(_, field), ParamValue::Double(v)) => {
                if !in_range(*v) {
                    return Err(out_of_range(format!("{v}")));
                }
                *field(p) = *v;
            }
            // A params file may write a whole number for a double.
            (Access::Double(..), ParamValue::Integer(v)) => {
                return self.set(p, &ParamValue::Double(*v as f64));
            }
            (Access::Count(_, field), ParamValue::Integer(v)) => {
                match usize::try_from(*v).ok().filter(|_| in_range(*v as f64)) {
                    Some(n) => *field(p) = n,
                    None => return Err(out_of_range(format!("{v}"))),
                }
            }
            (Access::PerPlanet(_, field), ParamValue::DoubleArray(v)) => {
                if v.len() > p.planets {
                    return Err(refused(
                        self.name.into(),
                        format!("{} entries", v.len()),
                        &format!("at most one entry per planet ({})", p.planets),
                    ));
                }
                if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !in_range(**x)) {
                    let name = format!("{}[{i}]", self.name);
                    return Err(refused(name, format!("{x}"), self.constraints));
                }
                *field(p) = v.clone();
            }
            (Access::Text(_, set), ParamValue::String(v)) => {
                if !set(p, v) {
                    return Err(out_of_range(format!("\"{v}\"")));
                }
            }
            (Access::Bool(_, field), ParamValue::Bool(b)) => *field(p) = *b,
            _ => {
                return Err(ParamError::Type {
                    name: self.name.into(),
                    expected: self.kind(),
                    got: format!("{value:?}"),
                });
            }
        }
        Ok(())
    }
}

/// ros2-client's built-in `use_sim_time`, described like ours. Its value lives in ros2-client's
/// parameter store, not in a [`ParamSet`]: the node and the params file reader hand it on.
pub mod use_sim_time {
    pub const NAME: &str = "use_sim_time";
    pub const DESCRIPTION: &str = "Pace the model against /clock (rosgraph_msgs/Clock) instead of the wall clock; the model stops when /clock stops";
    pub const CONSTRAINTS: &str = "true or false";
}

/// The spec of `name`.
pub fn spec_of(name: &str) -> Option<&'static ParamSpec> {
    SPECS.iter().find(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use gearbox_core::config::GearboxConfig;

    fn set() -> ParamSet {
        ParamSet::new(&GearboxConfig::default_preset(), 4, 27, 99)
    }

    /// A valid value of `s` other than `now` (the registry's own ranges and choices; for a
    /// string, the first of a few candidates the setter accepts).
    fn another_value(p: &ParamSet, s: &ParamSpec, now: &ParamValue) -> ParamValue {
        let inside = |lo: f64, hi: f64| {
            let x = lo + 0.37 * (hi - lo);
            if ParamValue::Double(x) == *now {
                lo + 0.61 * (hi - lo)
            } else {
                x
            }
        };
        match (s.access, s.range) {
            (Access::Double(..), Range::Closed(lo, hi)) => ParamValue::Double(inside(lo, hi)),
            (Access::PerPlanet(..), Range::Closed(lo, hi)) => ParamValue::DoubleArray(
                (0..p.planets)
                    .map(|i| inside(lo, hi) / (i + 1) as f64)
                    .collect(),
            ),
            (Access::Count(get, _), _) => ParamValue::Integer(*get(p) as i64 + 1),
            (Access::Bool(get, _), _) => ParamValue::Bool(!*get(p)),
            (Access::Text(..), _) => {
                let candidates = [
                    "interpolate",
                    "joint_states",
                    "hold",
                    "operating_point",
                    "gearbox_b",
                    "/tmp/t.yaml",
                ];
                candidates
                    .iter()
                    .map(|c| ParamValue::String(c.to_string()))
                    .find(|v| v != now && p.check(s.name, v).is_ok())
                    .unwrap_or_else(|| panic!("{}: no candidate value is accepted", s.name))
            }
            _ => panic!(
                "{}: no test value for {:?} in {:?}",
                s.name,
                s.kind(),
                s.range
            ),
        }
    }

    /// The registry is one table: no name in two entries, each entry's get gives a value of
    /// its type, and for every entry get → set → get round-trips a new value (and then the old
    /// one) through its own field and no other parameter's.
    #[test]
    fn every_spec_round_trips_through_its_own_field() {
        for (i, s) in SPECS.iter().enumerate() {
            assert!(
                SPECS[i + 1..].iter().all(|t| t.name != s.name),
                "`{}` is in two entries",
                s.name
            );
            assert_ne!(s.name, use_sim_time::NAME);
        }
        for s in SPECS {
            let mut p = set();
            let before = p.values();
            let old = p.get(s.name).unwrap();
            let kind = match old {
                ParamValue::Integer(_) => ParamKind::Integer,
                ParamValue::Double(_) => ParamKind::Double,
                ParamValue::String(_) => ParamKind::String,
                ParamValue::DoubleArray(_) => ParamKind::DoubleArray,
                ParamValue::Bool(_) => ParamKind::Bool,
            };
            assert_eq!(kind, s.kind(), "{}", s.name);
            let new = another_value(&p, s, &old);
            assert_ne!(new, old, "{}", s.name);
            assert_eq!(p.apply(s.name, &new), Ok(s.change), "{} = {new:?}", s.name);
            assert_eq!(p.get(s.name), Some(new.clone()), "{}", s.name);
            for ((name, was), (_, is)) in before.iter().zip(p.values()) {
                if *name != s.name {
                    assert_eq!(*was, is, "setting {} changed {name}", s.name);
                }
            }
            assert_eq!(p.apply(s.name, &old), Ok(s.change), "{} back", s.name);
            assert_eq!(p.values(), before, "{} back", s.name);
        }
    }

    /// Each range fits its type (a closed range on a number, a tooth range on an integer), and
    /// the words a ROS user reads state the same bounds as the number the value is checked
    /// against ("lo <= value <= hi unit" or "|value| <= hi unit", in SI or mm).
    #[test]
    fn the_constraints_state_the_checked_range() {
        let number = |t: &str| -> f64 {
            match t.split_once('/') {
                Some((a, b)) => a.parse::<f64>().unwrap() / b.parse::<f64>().unwrap(),
                None => t.parse().unwrap_or_else(|e| panic!("`{t}`: {e}")),
            }
        };
        let scale = |unit: Option<&str>| if unit == Some("mm") { 1e-3 } else { 1.0 };
        let mut closed = 0;
        for s in SPECS {
            match (s.range, s.kind()) {
                (Range::None, ParamKind::String | ParamKind::Bool) => continue,
                (Range::Tooth(_) | Range::TeethCount(_), ParamKind::Integer) => continue,
                (Range::Closed(..), ParamKind::Double | ParamKind::DoubleArray) => {}
                (r, k) => panic!("{}: range {r:?} on a {k:?}", s.name),
            }
            let Range::Closed(lo, hi) = s.range else {
                unreachable!()
            };
            let text = s.constraints.rsplit(", each ").next().unwrap();
            let (left, right) = text
                .split_once(" <= value <= ")
                .map(|(l, r)| (Some(l), r))
                .or_else(|| text.strip_prefix("|value| <= ").map(|r| (None, r)))
                .unwrap_or_else(|| panic!("{}: `{}` states no range", s.name, s.constraints));
            let mut words = right.split(' ');
            let top = number(words.next().unwrap());
            let unit = words.next();
            let k = scale(unit);
            let bottom = left.map_or(-top, number);
            for (stated, checked) in [(bottom * k, lo), (top * k, hi)] {
                assert!(
                    (stated - checked).abs() <= 1e-12 * checked.abs(),
                    "{}: `{}` states {stated}, the check uses {checked}",
                    s.name,
                    s.constraints
                );
            }
            closed += 1;
        }
        assert!(closed >= 20, "only {closed} closed ranges compared");
    }
}
