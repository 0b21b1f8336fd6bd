//! Results with their error bounds ([`Est`]) and the comparisons a finding makes of them
//! ([`Judge`]): each decided only outside the two sides' errors together.

use super::words::ALWAYS;
use super::{Check, Verdict, decide};
use serde::Serialize;
use std::ops::{Add, Div, Mul, Sub};

/// A result with the bound of its error, `v ± e` (e ≥ 0, absolute). Arithmetic propagates
/// the bound to first order, linearly (the worst case: errors are not assumed to cancel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Est {
    pub v: f64,
    pub e: f64,
}

impl Est {
    /// `v` known to the relative error `rel`.
    pub fn rel(v: f64, rel: f64) -> Est {
        Est {
            v,
            e: rel * v.abs(),
        }
    }

    /// A threshold or a count: no error.
    pub fn exact(v: f64) -> Est {
        Est { v, e: 0.0 }
    }

    pub fn abs(self) -> Est {
        Est {
            v: self.v.abs(),
            e: self.e,
        }
    }

    /// The larger / smaller of two, with its own error.
    pub fn max(self, o: Est) -> Est {
        if o.v > self.v { o } else { self }
    }

    pub fn min(self, o: Est) -> Est {
        if o.v < self.v { o } else { self }
    }

    /// `self > o`, decided outside both errors.
    pub fn gt(self, o: Est) -> Verdict {
        decide(self.v, o.v, self.e + o.e)
    }

    /// `(max − min) / mean of max and min` of `values` (how far apart "the same" values are).
    pub fn spread(values: &[Est]) -> Est {
        let max = values.iter().copied().fold(Est::exact(f64::MIN), Est::max);
        let min = values.iter().copied().fold(Est::exact(f64::MAX), Est::min);
        (max - min) / ((max + min) * 0.5).abs()
    }

    pub(crate) fn show(self) -> String {
        if self.e == 0.0 {
            num(self.v)
        } else {
            format!("{} ± {}", num(self.v), num(self.e))
        }
    }
}

impl Add for Est {
    type Output = Est;
    fn add(self, o: Est) -> Est {
        Est {
            v: self.v + o.v,
            e: self.e + o.e,
        }
    }
}

impl Sub for Est {
    type Output = Est;
    fn sub(self, o: Est) -> Est {
        Est {
            v: self.v - o.v,
            e: self.e + o.e,
        }
    }
}

impl Mul for Est {
    type Output = Est;
    fn mul(self, o: Est) -> Est {
        Est {
            v: self.v * o.v,
            e: self.v.abs() * o.e + o.v.abs() * self.e,
        }
    }
}

impl Mul<f64> for Est {
    type Output = Est;
    fn mul(self, k: f64) -> Est {
        Est {
            v: self.v * k,
            e: self.e * k.abs(),
        }
    }
}

impl Div for Est {
    type Output = Est;
    fn div(self, o: Est) -> Est {
        let v = self.v / o.v;
        Est {
            v,
            e: (self.e + v.abs() * o.e) / o.v.abs(),
        }
    }
}

/// Four significant digits, plain notation where it reads (the evidence texts).
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
    if x.abs() >= 1e-3 {
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// The values as `a, b, c` with `decimals` decimals (the evidence texts).
pub(crate) fn list(values: &[f64], decimals: usize) -> String {
    values
        .iter()
        .map(|v| format!("{v:.decimals$}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The comparisons of one finding, as they are made.
#[derive(Default)]
pub(crate) struct Judge {
    pub(crate) checks: Vec<Check>,
}

impl Judge {
    /// A comparison decided otherwise than by two sides (a count of steps, a combination).
    pub(crate) fn push(&mut self, verdict: Verdict, text: String) {
        self.checks.push(Check {
            verdict,
            text,
            sides: None,
        });
    }

    /// The claim `more > less`, shown as `text`.
    fn push_sides(&mut self, text: String, more: Est, less: Est) {
        let verdict = more.gt(less);
        self.checks.push(Check {
            verdict,
            text: format!("{text} {}", verdict.mark()),
            sides: Some([more, less]),
        });
    }

    /// Claim `a > b`.
    pub(crate) fn gt(&mut self, what: &str, a: Est, b: Est) {
        self.push_sides(format!("{what}: {} > {}", a.show(), b.show()), a, b);
    }

    /// Claim `a < b`.
    pub(crate) fn lt(&mut self, what: &str, a: Est, b: Est) {
        self.push_sides(format!("{what}: {} < {}", a.show(), b.show()), b, a);
    }

    /// Claim `lo < r < hi`; the side nearer its limit is the one that decides.
    pub(crate) fn within(&mut self, what: &str, r: Est, lo: f64, hi: f64) {
        let (more, less) = if r.v - lo < hi - r.v {
            (r, Est::exact(lo))
        } else {
            (Est::exact(hi), r)
        };
        let verdict = r.gt(Est::exact(lo)).and(Est::exact(hi).gt(r));
        self.checks.push(Check {
            verdict,
            text: format!(
                "{what}: {} < {} < {} {}",
                num(lo),
                r.show(),
                num(hi),
                verdict.mark()
            ),
            sides: Some([more, less]),
        });
    }

    /// Claim: `a` and `b` are ordered alike in two sets of cases (`a3 > b3` exactly when
    /// `a4 > b4`): held when both orders are decided and agree, failed when both are decided
    /// and differ, else undecided.
    pub(crate) fn same_order(&mut self, what: &str, first: (Est, Est), second: (Est, Est)) {
        let (v1, v2) = (first.0.gt(first.1), second.0.gt(second.1));
        let verdict = match (v1, v2) {
            (Verdict::Undecided, _) | (_, Verdict::Undecided) => Verdict::Undecided,
            _ if v1 == v2 => Verdict::Held,
            _ => Verdict::Failed,
        };
        let word = |v: Verdict| match v {
            Verdict::Held => ">",
            Verdict::Failed => "<",
            Verdict::Undecided => "≈",
        };
        self.push(
            verdict,
            format!(
                "{what}: {} {} {} and {} {} {} {}",
                first.0.show(),
                word(v1),
                first.1.show(),
                second.0.show(),
                word(v2),
                second.1.show(),
                verdict.mark()
            ),
        );
    }

    pub(crate) fn verdict(&self) -> Verdict {
        self.checks
            .iter()
            .fold(Verdict::Held, |v, c| v.and(c.verdict))
    }
}

/// The verdict of a claim that must hold "always": held when at least [`ALWAYS`] of the
/// `steps` decide it held, failed when more than 1 − [`ALWAYS`] decide it failed.
pub(crate) fn always(j: &mut Judge, what: &str, steps: impl Iterator<Item = Verdict>) {
    let (mut n, mut held, mut failed) = (0usize, 0usize, 0usize);
    for v in steps {
        n += 1;
        match v {
            Verdict::Held => held += 1,
            Verdict::Failed => failed += 1,
            Verdict::Undecided => {}
        }
    }
    let share = |k: usize| k as f64 / n.max(1) as f64;
    let v = if n == 0 {
        Verdict::Undecided
    } else if share(held) >= ALWAYS {
        Verdict::Held
    } else if share(failed) > 1.0 - ALWAYS {
        Verdict::Failed
    } else {
        Verdict::Undecided
    };
    j.push(
        v,
        format!(
            "{what}: held in {:.1}%, failed in {:.1}% of {n} steps (always: ≥ {:.0}%) {}",
            100.0 * share(held),
            100.0 * share(failed),
            100.0 * ALWAYS,
            v.mark()
        ),
    );
}
