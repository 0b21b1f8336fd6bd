//! The paper's findings (§2–4) as automated checks on a study's results. Each check states
//! the paper's claim, the numbers that decide it and the threshold that turns the words of the
//! paper ("much higher", "the same", "in phase", "always") into a test; one word has one
//! threshold everywhere, and thresholds are fixed here, not tuned per result. A finding whose
//! cases were not run is left out.
//!
//! Every number a finding compares carries the error the accuracy budget gives its kind
//! ([`super::budget::AccuracyBudget`]: planet means, planet peaks, sun and carrier forces,
//! stresses, load sharing, correlations), propagated linearly (worst case) through the
//! ratios, differences and spreads the finding forms ([`Est`]). A comparison is decided only
//! when the two sides differ by more than their errors together; otherwise it, and the
//! finding, is *undecided* ([`Verdict`]), counted apart from those that held or failed.

//!
//! The findings are grouped by the paper's sections ([`normal`]: §2 and §3.1, [`position`]:
//! §3.2, [`runout`]: §3.3, [`thickness`]: §3.4, [`overall`]: §4); the words' thresholds are in
//! [`words`], the error arithmetic in [`est`], and [`reasons`] says from a comparison's own
//! numbers why it failed or is undecided.

mod ctx;
pub mod est;
mod normal;
mod overall;
mod position;
pub mod reasons;
mod runout;
pub mod signals;
mod thickness;
pub mod words;

use super::StudyResults;
use super::budget::AccuracyBudget;
pub use est::Est;
use est::Judge;
use serde::Serialize;
pub use signals::{
    added_force_rms, correlation, harmonic_share, largest_rise, mesh_average, planet_mean_force,
    ripple, spread,
};
pub use words::MUCH;

/// What a finding or one of its comparisons came to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Held,
    Failed,
    /// The comparison turns on a difference within the results' own error.
    Undecided,
}

impl Verdict {
    /// ✓, ✗ or ? (the report's marks).
    pub fn mark(self) -> &'static str {
        match self {
            Verdict::Held => "✓",
            Verdict::Failed => "✗",
            Verdict::Undecided => "?",
        }
    }

    pub fn word(self) -> &'static str {
        match self {
            Verdict::Held => "held",
            Verdict::Failed => "failed",
            Verdict::Undecided => "undecided",
        }
    }

    /// Both (three-valued): failed if either failed, else undecided if either is, else held.
    pub fn and(self, other: Verdict) -> Verdict {
        use Verdict::*;
        match (self, other) {
            (Failed, _) | (_, Failed) => Failed,
            (Undecided, _) | (_, Undecided) => Undecided,
            _ => Held,
        }
    }

    /// Either (three-valued): held if either held, else undecided if either is, else failed.
    pub fn or(self, other: Verdict) -> Verdict {
        !(!self).and(!other)
    }
}

/// The opposite claim: held ↔ failed, undecided stays.
impl std::ops::Not for Verdict {
    type Output = Verdict;
    fn not(self) -> Verdict {
        match self {
            Verdict::Held => Verdict::Failed,
            Verdict::Failed => Verdict::Held,
            Verdict::Undecided => Verdict::Undecided,
        }
    }
}

/// The claim `value > limit` where the difference is known to within `margin` (≥ 0): held
/// when it exceeds the margin, failed when it falls short by more than the margin, undecided
/// in between. A non-finite value fails.
pub fn decide(value: f64, limit: f64, margin: f64) -> Verdict {
    if !(value.is_finite() && limit.is_finite() && margin.is_finite()) {
        return Verdict::Failed;
    }
    let d = value - limit;
    if d > margin {
        Verdict::Held
    } else if -d > margin {
        Verdict::Failed
    } else {
        Verdict::Undecided
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Check {
    pub verdict: Verdict,
    /// E.g. `sun mean / normal: 1.21 ± 0.27 > 3`.
    pub text: String,
    /// Where the comparison is one claim `more > less` of two numbers with their errors: the
    /// two (what [`reasons`] explains a verdict from).
    pub sides: Option<[Est; 2]>,
}

/// One checked finding.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// Short identifier, e.g. `normal4-ls`.
    pub id: &'static str,
    /// The paper's claim.
    pub claim: &'static str,
    /// Every comparison's verdict together ([`Verdict::and`]).
    pub verdict: Verdict,
    /// `verdict == Verdict::Held` (for callers that only ask whether it held).
    pub holds: bool,
    /// The numbers that decide it, and the threshold.
    pub evidence: String,
    /// The comparisons, each with its margin.
    pub checks: Vec<Check>,
}

impl Finding {
    /// The comparisons that did not hold (what a failed or undecided finding turns on).
    pub fn open_checks(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| c.verdict != Verdict::Held)
    }
}

/// How many findings held, failed and were undecided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Tally {
    pub held: usize,
    pub failed: usize,
    pub undecided: usize,
}

impl Tally {
    pub fn of(findings: &[Finding]) -> Tally {
        let mut t = Tally::default();
        for f in findings {
            match f.verdict {
                Verdict::Held => t.held += 1,
                Verdict::Failed => t.failed += 1,
                Verdict::Undecided => t.undecided += 1,
            }
        }
        t
    }

    pub fn total(&self) -> usize {
        self.held + self.failed + self.undecided
    }

    /// Findings decided either way.
    pub fn decided(&self) -> usize {
        self.held + self.failed
    }

    /// Issue 6's floor: at least 90% of the decided findings hold (false with none decided).
    pub fn meets_floor(&self) -> bool {
        self.decided() > 0 && 10 * self.held >= 9 * self.decided()
    }

    /// "30 held / 2 failed / 6 undecided of 38".
    pub fn headline(&self) -> String {
        format!(
            "{} held / {} failed / {} undecided of {}",
            self.held,
            self.failed,
            self.undecided,
            self.total()
        )
    }
}

/// How many of `findings` hold.
pub fn held(findings: &[Finding]) -> usize {
    Tally::of(findings).held
}

/// Every finding's id, in the order [`check_all`] reports them.
pub const IDS: [&str; 63] = [
    "sun-stress-largest",
    "wholethick-like-normal",
    "ls-proportional",
    "normal4-steady",
    "normal4-sun-carrier-small",
    "normal4-phases",
    "normal4-ls",
    "normal4-mesh-frequency",
    "normal3-identical",
    "normal3-teeth-in-contact",
    "sunpos4-much-higher",
    "sunpos3-much-higher",
    "sunpos4-modulated",
    "sunpos4-planets-same",
    "sunpos3-less-fluctuation",
    "ringpos-like-sunpos",
    "radial-close-to-normal",
    "tangential4-p1-highest",
    "tangential3-p1-highest",
    "position-proportional",
    "position4-sun-carrier-own",
    "tangential-most-planet",
    "tangential4-stress",
    "four-stronger-than-three",
    "sunrunout-higher",
    "sunrunout-planets",
    "sunrunout-like-sunpos",
    "sunrunout-shapes-like-sunpos",
    "sunrunout3-trends",
    "ringrunout-like-sunrunout",
    "ringrunout-carrier-cycle",
    "planetrunout-zero",
    "planetrunout-sun-carrier",
    "planetrunout-planets",
    "planetrunout4-phases",
    "planetrunout3-phases",
    "runout-proportional",
    "runout3-from-zero",
    "runout4-own-gear",
    "runout3-planet-greatest",
    "sunthick-between",
    "sunthick-rise-new-planet",
    "thickness-rise-dominant",
    "sunthick4-planets-same",
    "sunthick4-symmetric-phases",
    "sunthick-max-ls",
    "sunthick3-phases",
    "ringthick-like-sunthick",
    "planetthick-between",
    "planetthick4-order",
    "planetthick4-p1-always",
    "planetthick3",
    "thickness-own-gear",
    "thickness-trends-3-like-4",
    "thickness-least",
    "own-gear-overall",
    "planet-errors-hinder-ls",
    "errors-stronger-with-four",
    "planets-much-greater",
    "planet-forces-planet-errors",
    "tangential-runout-critical",
    "several-fold",
    "radial-little-effect",
];

pub(crate) struct Checker {
    pub(crate) out: Vec<Finding>,
}

impl Checker {
    pub(crate) fn add(
        &mut self,
        id: &'static str,
        claim: &'static str,
        check: Option<(Judge, String)>,
    ) {
        debug_assert!(IDS.contains(&id), "{id} is not in IDS");
        if let Some((judge, evidence)) = check {
            let verdict = judge.verdict();
            self.out.push(Finding {
                id,
                claim,
                verdict,
                holds: verdict == Verdict::Held,
                evidence,
                checks: judge.checks,
            });
        }
    }
}

/// Checks every finding whose cases are in `s`, against the committed accuracy budget.
pub fn check_all(s: &StudyResults) -> Vec<Finding> {
    check_all_with(s, &AccuracyBudget::committed())
}

/// Checks every finding whose cases are in `s`, each number known to the error `b` gives its
/// kind in its case.
pub fn check_all_with(s: &StudyResults, b: &AccuracyBudget) -> Vec<Finding> {
    let mut c = Checker { out: Vec::new() };
    let cx = ctx::Ctx { s, b };
    normal::check(&mut c, &cx);
    position::check(&mut c, &cx);
    runout::check(&mut c, &cx);
    thickness::check(&mut c, &cx);
    overall::check(&mut c, &cx);
    c.out
}

#[cfg(test)]
mod tests {
    use super::est::{Judge, always};
    use super::*;
    use Verdict::{Failed, Held, Undecided};

    /// A difference inside the margin is undecided; outside it, decided either way; the edge
    /// itself is undecided (the margin is a bound, not a tolerance to beat by zero).
    #[test]
    fn a_difference_inside_its_margin_is_undecided_and_outside_decided_either_way() {
        assert_eq!(decide(10.0, 9.0, 0.5), Held);
        assert_eq!(decide(9.0, 10.0, 0.5), Failed);
        assert_eq!(decide(10.0, 9.8, 0.5), Undecided);
        assert_eq!(decide(9.8, 10.0, 0.5), Undecided);
        assert_eq!(decide(10.5, 10.0, 0.5), Undecided);
        assert_eq!(decide(10.0, 9.0, 0.0), Held);
        assert_eq!(decide(f64::NAN, 9.0, 0.5), Failed);
        // Results with errors: 415 ± 46 against 408 ± 45 (the sun force under a sun
        // thickness error against normal, 11% each) is undecided; 493 ± 54 against
        // 3 × 408 ± 135 fails; 19351 ± 19 against 18043 ± 18 (planet means, 0.1%) holds.
        assert_eq!(Est::rel(415.0, 0.11).gt(Est::rel(408.0, 0.11)), Undecided);
        assert_eq!(
            Est::rel(493.0, 0.11).gt(Est::rel(408.0, 0.11) * 3.0),
            Failed
        );
        assert_eq!(Est::rel(19351.0, 0.001).gt(Est::rel(18043.0, 0.001)), Held);
    }

    #[test]
    fn verdicts_combine_three_valued() {
        for v in [Held, Failed, Undecided] {
            assert_eq!(Held.and(v), v);
            assert_eq!(Failed.and(v), Failed);
            assert_eq!(Failed.or(v), v);
            assert_eq!(Held.or(v), Held);
        }
        assert_eq!(Undecided.and(Undecided), Undecided);
        assert_eq!(Undecided.or(Failed), Undecided);
        assert_eq!(!Undecided, Undecided);
        assert_eq!(!Held, Failed);
    }

    /// First-order linear propagation: sums add absolute errors, products and quotients add
    /// relative ones.
    #[test]
    fn errors_propagate_linearly() {
        let (a, b) = (Est::rel(100.0, 0.1), Est::rel(50.0, 0.02));
        let close = |e: Est, v: f64, err: f64| (e.v - v).abs() < 1e-9 && (e.e - err).abs() < 1e-9;
        assert!(close(a + b, 150.0, 11.0));
        assert!(close(a - b, 50.0, 11.0));
        assert!(close(a * b, 5000.0, 5000.0 * 0.12));
        assert!(close(a / b, 2.0, 2.0 * 0.12));
        assert!(close(a * 3.0, 300.0, 30.0));
        // Spread of 99 ± 0.099 and 101 ± 0.101 about their mean of 100 ± 0.1: (2 ± 0.2) /
        // (100 ± 0.1) = 2% ± (0.2 + 0.02 × 0.1) / 100.
        let s = Est::spread(&[Est::rel(99.0, 0.001), Est::rel(101.0, 0.001)]);
        assert!(close(s, 0.02, 0.00202), "{s:?}");
    }

    #[test]
    fn a_finding_is_as_its_worst_comparison_and_the_tally_counts_it_apart() {
        let mut j = Judge::default();
        j.gt("a", Est::exact(2.0), Est::exact(1.0));
        assert_eq!(j.verdict(), Held);
        j.lt("b", Est::rel(1.0, 0.1), Est::exact(1.05));
        assert_eq!(j.verdict(), Undecided);
        assert!(
            j.checks[1].text.contains("1.000 ± 0.1000 < 1.050 ?"),
            "{}",
            j.checks[1].text
        );
        let mut c = Checker { out: Vec::new() };
        c.add("normal4-ls", "", Some((j, String::new())));
        let mut k = Judge::default();
        k.gt("c", Est::exact(1.0), Est::exact(2.0));
        c.add("normal4-steady", "", Some((k, String::new())));
        c.add("several-fold", "", None);
        assert_eq!(
            c.out.len(),
            2,
            "a finding whose cases were not run is left out"
        );
        assert_eq!(c.out[0].verdict, Undecided);
        assert!(!c.out[0].holds);
        assert_eq!(c.out[0].open_checks().count(), 1);
        let t = Tally::of(&c.out);
        assert_eq!((t.held, t.failed, t.undecided), (0, 1, 1));
        assert_eq!(t.headline(), "0 held / 1 failed / 1 undecided of 2");
        assert!(!t.meets_floor());
        // The floor is on the decided: 9 held, 1 failed, any number undecided meets it;
        // 8 held, 1 failed does not.
        let floor = |held, failed, undecided| {
            Tally {
                held,
                failed,
                undecided,
            }
            .meets_floor()
        };
        assert!(floor(9, 1, 30));
        assert!(!floor(8, 1, 0));
        assert!(!floor(0, 0, 5), "nothing decided meets no floor");
    }

    /// "Always": held at ≥ 95% of the steps held, failed at > 5% failed, else undecided.
    #[test]
    fn always_needs_95_percent_of_the_steps() {
        let run = |held: usize, failed: usize, undecided: usize| {
            let mut j = Judge::default();
            let steps = std::iter::repeat_n(Held, held)
                .chain(std::iter::repeat_n(Failed, failed))
                .chain(std::iter::repeat_n(Undecided, undecided));
            always(&mut j, "x", steps);
            j.verdict()
        };
        assert_eq!(run(95, 5, 0), Held);
        assert_eq!(run(94, 6, 0), Failed);
        assert_eq!(run(94, 1, 5), Undecided);
        assert_eq!(run(0, 0, 0), Undecided);
    }

    /// One order in two sets of cases: held when both orders are decided and agree, failed
    /// when decided and opposite, undecided when either is inside its errors.
    #[test]
    fn the_same_order_needs_both_orders_decided() {
        let order = |a: (f64, f64), b: (f64, f64)| {
            let mut j = Judge::default();
            let e = |v: f64| Est::rel(v, 0.01);
            j.same_order("q", (e(a.0), e(a.1)), (e(b.0), e(b.1)));
            j.verdict()
        };
        assert_eq!(order((10.0, 5.0), (8.0, 4.0)), Held);
        assert_eq!(order((5.0, 10.0), (4.0, 8.0)), Held);
        assert_eq!(order((10.0, 5.0), (4.0, 8.0)), Failed);
        assert_eq!(order((10.0, 9.95), (8.0, 4.0)), Undecided);
    }

    /// Every word's threshold is the one the report's table shows.
    #[test]
    fn the_words_table_shows_each_threshold() {
        use words::*;
        let table: String = words().iter().map(|(w, r)| format!("{w}: {r}\n")).collect();
        for v in [
            format!("factor of {MUCH}"),
            format!("within {}%", 100.0 * SAME_MEAN),
            format!("within {}%", 100.0 * SAME_PEAK),
            format!("above / below {IN_PHASE}"),
            format!("factor of {ALIKE}"),
            format!("{}–{}", PROPORTION.0, PROPORTION.1),
            format!("{}% of the steps", 100.0 * ALWAYS),
            format!("{}% of the variance", 100.0 * MOSTLY),
            format!("{RAPID_CYCLES} mesh cycles"),
        ] {
            assert!(table.contains(&v), "{v} not in\n{table}");
        }
    }

    #[test]
    fn every_finding_id_is_unique() {
        let mut ids = IDS.to_vec();
        ids.sort_unstable();
        let n = ids.len();
        ids.dedup();
        assert_eq!(ids.len(), n, "a finding id is used twice");
    }
}
