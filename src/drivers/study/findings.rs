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

use super::budget::AccuracyBudget;
use super::{CaseResult, ErrorKind, StudyResults};
use serde::Serialize;
use std::ops::{Add, Div, Mul, Sub};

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

/// A result with the bound of its error, `v ± e` (e ≥ 0, absolute). Arithmetic propagates
/// the bound to first order, linearly (the worst case: errors are not assumed to cancel).
#[derive(Debug, Clone, Copy, PartialEq)]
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

    fn show(self) -> String {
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
fn num(x: f64) -> String {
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

/// One comparison of a finding, with its numbers, margin and verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    pub verdict: Verdict,
    /// E.g. `sun mean / normal: 1.21 ± 0.27 > 3`.
    pub text: String,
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

/// The comparisons of one finding, as they are made.
#[derive(Default)]
struct Judge {
    checks: Vec<Check>,
}

impl Judge {
    fn push(&mut self, verdict: Verdict, text: String) {
        self.checks.push(Check { verdict, text });
    }

    /// Claim `a > b`.
    fn gt(&mut self, what: &str, a: Est, b: Est) {
        let v = a.gt(b);
        self.push(
            v,
            format!("{what}: {} > {} {}", a.show(), b.show(), v.mark()),
        );
    }

    /// Claim `a < b`.
    fn lt(&mut self, what: &str, a: Est, b: Est) {
        let v = b.gt(a);
        self.push(
            v,
            format!("{what}: {} < {} {}", a.show(), b.show(), v.mark()),
        );
    }

    /// Claim `lo < r < hi`.
    fn within(&mut self, what: &str, r: Est, lo: f64, hi: f64) {
        let v = r.gt(Est::exact(lo)).and(Est::exact(hi).gt(r));
        self.push(
            v,
            format!(
                "{what}: {} < {} < {} {}",
                num(lo),
                r.show(),
                num(hi),
                v.mark()
            ),
        );
    }

    fn verdict(&self) -> Verdict {
        self.checks
            .iter()
            .fold(Verdict::Held, |v, c| v.and(c.verdict))
    }
}

/// Every finding's id, in the order [`check_all`] reports them.
pub const IDS: [&str; 55] = [
    "sun-stress-largest",
    "normal4-steady",
    "normal4-sun-carrier-small",
    "normal4-phases",
    "normal4-ls",
    "normal4-mesh-frequency",
    "normal3-identical",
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
    "sunrunout3-trends",
    "ringrunout-like-sunrunout",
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
    "sunthick4-planets-same",
    "sunthick4-symmetric-phases",
    "sunthick-max-ls",
    "sunthick3-phases",
    "ringthick-like-sunthick",
    "planetthick-between",
    "planetthick4-order",
    "planetthick3",
    "thickness-own-gear",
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

const E25: f64 = 25e-6;
const E50: f64 = 50e-6;

/// "Much higher / much smaller / much larger": a factor of 3.
pub(super) const MUCH: f64 = 3.0;
/// "The same" (and "almost the same") mean: within 1%; peak or peak-to-peak: within 5%.
const SAME_MEAN: f64 = 0.01;
const SAME_PEAK: f64 = 0.05;
/// "In phase" / "the same phases": correlation of the mesh-averaged signals above 0.8;
/// "different phases": below it.
const IN_PHASE: f64 = 0.8;
/// "About the same" / "like" / "similar magnitudes": within a factor of 2.
const ALIKE: f64 = 2.0;
/// "In proportion": the 50 µm increment over normal is 2 ± 0.4 times the 25 µm one.
const PROPORTION: (f64, f64) = (1.6, 2.4);
/// "Always": in at least 95% of the steps.
const ALWAYS: f64 = 0.95;
/// "Zero" sun and carrier forces: below 1% of a planet's mean force; "decreased to zero"
/// (a minimum of a fluctuating force): below 15% of its maximum.
const ZERO: f64 = 0.01;
const FALLS_TO_ZERO: f64 = 0.15;

/// The signal averaged over one mesh period (centred moving average): what remains is the
/// modulation at the carrier rotation and slower.
pub fn mesh_average(v: &[f64], dt: f64, mesh_frequency: f64) -> Vec<f64> {
    let w = ((1.0 / mesh_frequency / dt).round() as usize).max(1);
    let half = w / 2;
    let mut prefix = Vec::with_capacity(v.len() + 1);
    prefix.push(0.0);
    for &x in v {
        prefix.push(prefix[prefix.len() - 1] + x);
    }
    (0..v.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + w - half).min(v.len()));
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// Pearson correlation of two signals of equal length.
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa == 0.0 || sbb == 0.0 {
        return 0.0;
    }
    sab / (saa * sbb).sqrt()
}

/// Share of a signal's variance at the first `harmonics` multiples of `frequency`.
pub fn harmonic_share(v: &[f64], dt: f64, frequency: f64, harmonics: usize) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let variance = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    let mut power = 0.0;
    for k in 1..=harmonics {
        let w = 2.0 * std::f64::consts::PI * frequency * k as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (i, x) in v.iter().enumerate() {
            let (s, c) = (w * i as f64 * dt).sin_cos();
            re += (x - mean) * c;
            im -= (x - mean) * s;
        }
        let amplitude = 2.0 * (re * re + im * im).sqrt() / n;
        power += amplitude * amplitude / 2.0;
    }
    if variance > 0.0 {
        power / variance
    } else {
        0.0
    }
}

/// The values as `a, b, c` with `decimals` decimals (the evidence texts).
fn list(values: &[f64], decimals: usize) -> String {
    values
        .iter()
        .map(|v| format!("{v:.decimals$}"))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) fn spread(values: &[f64]) -> f64 {
    let max = values.iter().cloned().fold(f64::MIN, f64::max);
    let min = values.iter().cloned().fold(f64::MAX, f64::min);
    (max - min) / (0.5 * (max + min)).abs().max(f64::MIN_POSITIVE)
}

/// The force the error adds: rms over the run of the vector difference between the error
/// case and the normal case of the same planet count (same start, same kinematics, so the
/// signals are in step). The mean of |F| is not additive when the normal case has a
/// fluctuating force of its own; the vector difference is, for a linear response.
pub(super) fn added_force_rms(e: &CaseResult, n: &CaseResult, carrier: bool) -> f64 {
    let (a, b) = if carrier {
        (&e.series.carrier_vector, &n.series.carrier_vector)
    } else {
        (&e.series.sun_vector, &n.series.sun_vector)
    };
    let k = a.len().min(b.len());
    let sum: f64 = (0..k)
        .map(|i| (a[i][0] - b[i][0]).powi(2) + (a[i][1] - b[i][1]).powi(2))
        .sum();
    (sum / k.max(1) as f64).sqrt()
}

pub(super) fn planet_mean_force(r: &CaseResult) -> f64 {
    let p = &r.metrics.planets;
    p.iter().map(|s| s.mean).sum::<f64>() / p.len() as f64
}

fn averaged(r: &CaseResult, i: usize) -> Vec<f64> {
    mesh_average(&r.series.planets[i], r.series.dt, r.series.mesh_frequency)
}

fn averaged_p2p(r: &CaseResult, i: usize) -> f64 {
    let a = averaged(r, i);
    // Half a mesh period at each end is a partial window.
    let trim = ((0.5 / r.series.mesh_frequency / r.series.dt) as usize).min(a.len() / 4);
    let core = &a[trim..a.len() - trim];
    super::Stat::of(core).peak_to_peak
}

struct Checker {
    out: Vec<Finding>,
}

impl Checker {
    fn add(&mut self, id: &'static str, claim: &'static str, check: Option<(Judge, String)>) {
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

/// The verdict of a claim that must hold "always": held when at least [`ALWAYS`] of the
/// `steps` decide it held, failed when more than 1 − [`ALWAYS`] decide it failed.
fn always(j: &mut Judge, what: &str, steps: impl Iterator<Item = Verdict>) {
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

/// The sun's thickness-error run (paper §2: a quarter of the teeth from tooth 0, as
/// [`ErrorKind::errors`] sets it): where it is against planet `i` at step `k`, in tooth
/// pitches: tooth m of the sun faces the planet when this is m, so the run faces it between
/// 0 and `run − 1`; it decreases as the sun turns forward against the carrier.
fn run_offset(r: &CaseResult, k: usize, i: usize) -> f64 {
    let z = r.series.sun_teeth as f64;
    let pitch = 2.0 * std::f64::consts::PI / z;
    ((r.series.planet_angles[i] - r.series.sun_relative_angle[k]) / pitch).rem_euclid(z)
}

fn sun_run_teeth(r: &CaseResult) -> f64 {
    (r.series.sun_teeth as f64 / 4.0).round()
}

/// Checks every finding whose cases are in `s`, against the committed accuracy budget.
pub fn check_all(s: &StudyResults) -> Vec<Finding> {
    check_all_with(s, &AccuracyBudget::committed())
}

/// Checks every finding whose cases are in `s`, each number known to the error `b` gives its
/// kind.
pub fn check_all_with(s: &StudyResults, b: &AccuracyBudget) -> Vec<Finding> {
    use ErrorKind::*;
    let mut c = Checker { out: Vec::new() };
    let n4 = s.normal(4);
    let n3 = s.normal(3);
    // The budget's kinds of result, each number with the errors of its own case (`r`).
    let e_of = |r: &CaseResult| b.of(&r.case).0;
    let pm = |r: &CaseResult, v: f64| Est::rel(v, e_of(r).planet_mean);
    let pp = |r: &CaseResult, v: f64| Est::rel(v, e_of(r).planet_peak);
    let scm = |r: &CaseResult, v: f64| Est::rel(v, e_of(r).sun_carrier_mean);
    let scp = |r: &CaseResult, v: f64| Est::rel(v, e_of(r).sun_carrier_peak_to_peak);
    // A force added to normal by an error (a difference of two cases): the worse case's.
    let added = |r: &CaseResult, n: &CaseResult, v: f64| {
        Est::rel(v, e_of(r).sun_carrier_mean.max(e_of(n).sun_carrier_mean))
    };
    let st = |v: f64| Est::rel(v, b.stress);
    // Peak and overload sharing follow the planet peaks, mean sharing the planet means.
    let ls = |r: &CaseResult, v: f64| Est::rel(v, e_of(r).planet_peak);
    let lsm = |r: &CaseResult, v: f64| Est::rel(v, e_of(r).planet_mean);
    let corr = |v: f64| Est {
        v,
        e: b.correlation,
    };
    let x = Est::exact;
    let spread_of = |r: &CaseResult, v: &[f64], f: &dyn Fn(&CaseResult, f64) -> Est| {
        Est::spread(&v.iter().map(|&y| f(r, y)).collect::<Vec<_>>())
    };
    let peak_planet = |r: &CaseResult| r.metrics.planets.iter().map(|p| p.max).fold(0.0, f64::max);
    let position = [SunPosition, RingPosition, PlanetRadial, PlanetTangential];
    let runouts = [SunRunout, RingRunout, PlanetRunout];
    let thicknesses = [SunThickness, RingThickness, PlanetThickness];
    // "Position and runout errors" beside which thickness errors are small: all but the
    // planet radial error, which the paper itself finds close to normal.
    let strong = [
        SunPosition,
        RingPosition,
        PlanetTangential,
        SunRunout,
        RingRunout,
        PlanetRunout,
    ];

    // §2: the sun's stresses are the largest of any gear.
    c.add(
        "sun-stress-largest",
        "The maximum stresses of the sun gear were always larger than those of the other gears (§2; largest |principal fillet stress| of each gear, every case).",
        (!s.results.is_empty()).then(|| {
            let mut j = Judge::default();
            let mut worst: Option<(f64, String)> = None;
            for r in &s.results {
                let m = &r.metrics;
                let other = m.planet_abs_stress.iter().copied().fold(m.ring_abs_stress, f64::max);
                j.gt(&format!("{} sun vs largest other [MPa]", r.case.name()), st(m.sun_abs_stress * 1e-6), st(other * 1e-6));
                let q = m.sun_abs_stress / other;
                if worst.as_ref().is_none_or(|w| q < w.0) {
                    worst = Some((q, format!("{}: sun {:.1} MPa, ring {:.1} MPa, planets {} MPa", r.case.name(), m.sun_abs_stress * 1e-6, m.ring_abs_stress * 1e-6, list(&m.planet_abs_stress.iter().map(|v| v * 1e-6).collect::<Vec<_>>(), 1))));
                }
            }
            let (q, text) = worst.unwrap_or_default();
            (j, format!("least sun / other ratio ×{q:.3} in {text}"))
        }),
    );

    // Normal, 4 planets.
    c.add(
        "normal4-steady",
        "Normal, 4 planets: steady state after a short transient.",
        n4.map(|n| {
            let a = averaged(n, 0);
            let h = a.len() / 2;
            let (m1, m2) = (super::Stat::of(&a[..h]).mean, super::Stat::of(&a[h..]).mean);
            let d = ((pm(n, m1) - pm(n, m2)) / pm(n, m2)).abs();
            let mut j = Judge::default();
            j.lt("relative change of planet 1's mean between the halves", d, x(SAME_MEAN));
            (j, format!("planet 1 mean force {m1:.1} N (first half of the revolution) vs {m2:.1} N (second half)"))
        }),
    );
    c.add(
        "normal4-sun-carrier-small",
        "Normal, 4 planets: sun and carrier bearing forces much smaller than planet forces.",
        n4.map(|n| {
            let p = planet_mean_force(n);
            let (sm, cm) = (n.metrics.sun.max, n.metrics.carrier.max);
            let mut j = Judge::default();
            j.gt("mean planet vs 3 × peak sun [N]", pm(n, p), scp(n, sm) * MUCH);
            j.gt("mean planet vs 3 × peak carrier [N]", pm(n, p), scp(n, cm) * MUCH);
            (j, format!("peak sun {sm:.0} N, peak carrier {cm:.0} N, mean planet {p:.0} N (much smaller: a third)"))
        }),
    );
    c.add(
        "normal4-phases",
        "Normal, 4 planets: the planets have different phases (unequal spacing).",
        n4.map(|n| {
            let mut j = Judge::default();
            let mut cs = Vec::new();
            let p = &n.series.planets;
            for a in 0..p.len() {
                for b2 in a + 1..p.len() {
                    let r = correlation(&p[a], &p[b2]);
                    cs.push(format!("p{}–p{} {r:.2}", a + 1, b2 + 1));
                    j.lt(
                        &format!("correlation p{}–p{}", a + 1, b2 + 1),
                        corr(r),
                        x(IN_PHASE),
                    );
                }
            }
            (
                j,
                format!(
                    "correlation of the planet forces {} (different phases: below {IN_PHASE})",
                    cs.join(", ")
                ),
            )
        }),
    );
    c.add(
        "normal4-ls",
        "Normal, 4 planets: LS about 25% each, small overload.",
        n4.map(|n| {
            let l: Vec<f64> = n.metrics.load_sharing.iter().map(|l| l.mean).collect();
            let mut j = Judge::default();
            for (i, &v) in l.iter().enumerate() {
                j.lt(
                    &format!("|LS{} − 25%|", i + 1),
                    (lsm(n, v) - x(0.25)).abs(),
                    x(0.02),
                );
            }
            j.lt(
                "overload sharing",
                ls(n, n.metrics.overload_sharing),
                x(1.1),
            );
            (
                j,
                format!(
                    "mean LS {} %; overload sharing {:.4} (thresholds 25 ± 2%, < 1.1)",
                    l.iter()
                        .map(|v| format!("{:.2}", 100.0 * v))
                        .collect::<Vec<_>>()
                        .join(", "),
                    n.metrics.overload_sharing
                ),
            )
        }),
    );
    c.add(
        "normal4-mesh-frequency",
        "Normal, 4 planets: forces fluctuate at the mesh frequency.",
        n4.map(|n| {
            let share = harmonic_share(&n.series.planets[0], n.series.dt, n.series.mesh_frequency, 5);
            let mut j = Judge::default();
            // The share is a ratio of the ripple's powers: known to the planet peaks' error.
            j.gt("share of planet 1's variance at the mesh harmonics", Est { v: share, e: e_of(n).planet_peak }, x(0.5));
            (j, format!("{:.0}% of planet 1's force variance is at the mesh frequency {:.1} Hz and its harmonics 2–5 (threshold 50%)", 100.0 * share, n.series.mesh_frequency))
        }),
    );

    // Normal, 3 planets.
    c.add(
        "normal3-identical",
        "Normal, 3 planets: all planet forces identical; sun and carrier bearing forces zero.",
        n3.map(|n| {
            let p = planet_mean_force(n);
            let worst = (0..n.series.time.len())
                .map(|k| spread(&n.series.planets.iter().map(|v| v[k]).collect::<Vec<_>>()))
                .fold(0.0, f64::max);
            let (sm, cm) = (n.metrics.sun.max, n.metrics.carrier.max);
            let mut j = Judge::default();
            // A symmetry of the model, which no time-step error breaks: no margin.
            j.lt("largest planet-to-planet difference at any step (relative)", x(worst), x(1e-3));
            j.lt("peak sun vs 1% of a planet's mean [N]", scp(n, sm), pm(n, p) * ZERO);
            j.lt("peak carrier vs 1% of a planet's mean [N]", scp(n, cm), pm(n, p) * ZERO);
            (j, format!("largest planet-to-planet difference {:.4}% at any step (threshold 0.1%); peak sun {sm:.2} N, carrier {cm:.2} N (zero: below 1% of {p:.0} N)", 100.0 * worst))
        }),
    );

    // Sun and ring position errors.
    for (planets, id) in [(4, "sunpos4-much-higher"), (3, "sunpos3-much-higher")] {
        let claim = if planets == 4 {
            "Sun position error, 4 planets: mean and peak-to-peak of the sun and carrier forces much higher than normal."
        } else {
            "Sun position error, 3 planets: same trends (sun and carrier forces much higher than normal)."
        };
        c.add(
            id,
            claim,
            s.normal(planets).zip(s.get(planets, SunPosition, E25)).map(|(n, e)| {
                let (a, bb) = (&e.metrics, &n.metrics);
                let mut j = Judge::default();
                j.gt("sun mean vs 3 × normal [N]", scm(e, a.sun.mean), scm(n, bb.sun.mean) * MUCH);
                j.gt("carrier mean vs 3 × normal [N]", scm(e, a.carrier.mean), scm(n, bb.carrier.mean) * MUCH);
                j.gt("sun p-p vs 3 × normal [N]", scp(e, a.sun.peak_to_peak), scp(n, bb.sun.peak_to_peak) * MUCH);
                j.gt("carrier p-p vs 3 × normal [N]", scp(e, a.carrier.peak_to_peak), scp(n, bb.carrier.peak_to_peak) * MUCH);
                (
                    j,
                    format!(
                        "sun mean {:.0} vs {:.0} N, p-p {:.0} vs {:.0} N; carrier mean {:.0} vs {:.0} N, p-p {:.0} vs {:.0} N (much higher: ×3, means and p-p alike)",
                        a.sun.mean, bb.sun.mean, a.sun.peak_to_peak, bb.sun.peak_to_peak,
                        a.carrier.mean, bb.carrier.mean, a.carrier.peak_to_peak, bb.carrier.peak_to_peak
                    ),
                )
            }),
        );
    }
    c.add(
        "sunpos4-modulated",
        "Sun position error: planet forces modulated as the planets go round.",
        n4.zip(s.get(4, SunPosition, E25)).map(|(n, e)| {
            let (a, bb) = (averaged_p2p(e, 0), averaged_p2p(n, 0));
            let mut j = Judge::default();
            j.gt("planet 1 carrier-rate variation vs 3 × normal [N]", pp(e, a), pp(n, bb) * MUCH);
            (j, format!("planet 1's mesh-averaged force varies by {a:.0} N over the revolution, {bb:.0} N in normal conditions (threshold ×3)"))
        }),
    );
    c.add(
        "sunpos4-planets-same",
        "Sun position error: all planet bearing forces and the load sharing had the same mean and peak-to-peak.",
        s.get(4, SunPosition, E25).map(|e| {
            let m = &e.metrics;
            let means: Vec<f64> = m.planets.iter().map(|p| p.mean).collect();
            let p2p: Vec<f64> = m.planets.iter().map(|p| p.peak_to_peak).collect();
            let lmean: Vec<f64> = m.load_sharing.iter().map(|l| l.mean).collect();
            let lp2p: Vec<f64> = m.load_sharing.iter().map(|l| l.peak_to_peak).collect();
            let mut j = Judge::default();
            j.lt("spread of the planet means", spread_of(e, &means, &pm), x(SAME_MEAN));
            j.lt("spread of the planet p-p", spread_of(e, &p2p, &pp), x(SAME_PEAK));
            j.lt("spread of the mean LS", spread_of(e, &lmean, &lsm), x(SAME_MEAN));
            j.lt("spread of the LS p-p", spread_of(e, &lp2p, &ls), x(SAME_PEAK));
            (
                j,
                format!(
                    "planet means spread {:.2}%, peak-to-peak {} N spread {:.1}%; LS p-p {} % spread {:.1}% (the same: 1% for means, 5% for p-p)",
                    100.0 * spread(&means),
                    list(&p2p, 0),
                    100.0 * spread(&p2p),
                    list(&lp2p.iter().map(|v| 100.0 * v).collect::<Vec<_>>(), 2),
                    100.0 * spread(&lp2p)
                ),
            )
        }),
    );
    c.add(
        "sunpos3-less-fluctuation",
        "Sun position error, 3 planets: less fluctuation than with 4 (of the sun and carrier forces the paper's Figs 5–6 show).",
        s.get(4, SunPosition, E25).zip(s.get(3, SunPosition, E25)).map(|(e4, e3)| {
            let f = |r: &CaseResult, st: &super::Stat| scp(r, st.peak_to_peak) / scm(r, st.mean);
            let mut j = Judge::default();
            j.lt("sun p-p / mean, 3 vs 4 planets", f(e3, &e3.metrics.sun), f(e4, &e4.metrics.sun));
            j.lt("carrier p-p / mean, 3 vs 4 planets", f(e3, &e3.metrics.carrier), f(e4, &e4.metrics.carrier));
            (
                j,
                format!(
                    "peak-to-peak / mean of the sun force {:.0}% (3 planets) vs {:.0}% (4), of the carrier force {:.0}% vs {:.0}%",
                    100.0 * f(e3, &e3.metrics.sun).v, 100.0 * f(e4, &e4.metrics.sun).v, 100.0 * f(e3, &e3.metrics.carrier).v, 100.0 * f(e4, &e4.metrics.carrier).v
                ),
            )
        }),
    );
    c.add(
        "ringpos-like-sunpos",
        "Ring position error: qualitatively the same as sun position error.",
        s.get(4, SunPosition, E25).zip(s.get(4, RingPosition, E25)).map(|(sp, rp)| {
            let rs = scm(rp, rp.metrics.sun.mean) / scm(sp, sp.metrics.sun.mean);
            let rc = scm(rp, rp.metrics.carrier.mean) / scm(sp, sp.metrics.carrier.mean);
            let means: Vec<f64> = rp.metrics.planets.iter().map(|p| p.mean).collect();
            let mut j = Judge::default();
            j.within("ring / sun position, sun mean", rs, 1.0 / ALIKE, ALIKE);
            j.within("ring / sun position, carrier mean", rc, 1.0 / ALIKE, ALIKE);
            j.lt("spread of the planet means", spread_of(rp, &means, &pm), x(SAME_MEAN));
            (j, format!("ring/sun position: sun force mean ×{:.2}, carrier ×{:.2} (threshold ½–2); planet means spread {:.2}%", rs.v, rc.v, 100.0 * spread(&means)))
        }),
    );

    // Planet position errors.
    c.add(
        "radial-close-to-normal",
        "Planet radial position error: close to normal, carrier force slightly higher.",
        n4.zip(s.get(4, PlanetRadial, E25)).map(|(n, e)| {
            let mut j = Judge::default();
            let mut worst: f64 = 0.0;
            for (i, (a, bb)) in e.metrics.planets.iter().zip(&n.metrics.planets).enumerate() {
                let d = ((pm(e, a.mean) - pm(n, bb.mean)) / pm(n, bb.mean)).abs();
                worst = worst.max(d.v);
                j.lt(&format!("planet {} mean, relative change from normal", i + 1), d, x(SAME_MEAN));
            }
            // The rms, not the mean magnitude: a small added force of another phase than the
            // normal case's fluctuating carrier force raises the rms but can leave the mean of
            // |F| unchanged (both are shown).
            let rms = |v: &[f64]| (v.iter().map(|y| y * y).sum::<f64>() / v.len() as f64).sqrt();
            let rc = scm(e, rms(&e.series.carrier)) / scm(n, rms(&n.series.carrier));
            let mc = e.metrics.carrier.mean / n.metrics.carrier.mean;
            j.gt("carrier rms / normal (slightly higher)", rc, x(1.0));
            j.lt("carrier rms / normal (but not much)", rc, x(MUCH));
            (j, format!("planet means within {:.2}% of normal (threshold 1%); carrier force rms ×{:.4} of normal (threshold 1–3; mean ×{mc:.4})", 100.0 * worst, rc.v))
        }),
    );
    for (planets, id) in [(4, "tangential4-p1-highest"), (3, "tangential3-p1-highest")] {
        c.add(
            id,
            if planets == 4 {
                "Planet tangential position error, 4 planets: planet 1 always carries the highest load."
            } else {
                "Planet tangential position error, 3 planets: planet 1 always carries the highest load."
            },
            s.get(planets, PlanetTangential, E25).map(|e| {
                let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
                let mut j = Judge::default();
                for (i, &m) in means.iter().enumerate().skip(1) {
                    j.gt(&format!("planet 1 vs planet {} mean [N]", i + 1), pm(e, means[0]), pm(e, m));
                }
                let series = &e.series.planets;
                always(
                    &mut j,
                    "planet 1's mesh-averaged force the highest",
                    (0..e.series.time.len()).map(|k| {
                        let m = mesh_average_at(series, e, k);
                        m.iter().skip(1).fold(Verdict::Held, |v, &y| v.and(pm(e, m[0]).gt(pm(e, y))))
                    }),
                );
                (j, format!("mean planet forces {} N", list(&means, 0)))
            }),
        );
    }
    c.add(
        "position-proportional",
        "Position errors other than planet radial raise sun and carrier forces in proportion to the error size.",
        n4.and_then(|n| {
            let mut evidence = Vec::new();
            let mut j = Judge::default();
            for kind in [SunPosition, RingPosition, PlanetTangential] {
                let (a, bb) = (s.get(4, kind, E25)?, s.get(4, kind, E50)?);
                for (body, carrier) in [("sun", false), ("carrier", true)] {
                    let ratio = added(bb, n, added_force_rms(bb, n, carrier)) / added(a, n, added_force_rms(a, n, carrier));
                    j.within(&format!("{} {body}, 50 / 25 µm", kind.label()), ratio, PROPORTION.0, PROPORTION.1);
                    evidence.push(format!("{} {body} ×{:.2}", kind.label(), ratio.v));
                }
            }
            Some((j, format!("force added by the error (rms of the vector difference from normal), 50 µm / 25 µm: {} (threshold 1.6–2.4)", evidence.join("; "))))
        }),
    );
    c.add(
        "position4-sun-carrier-own",
        "Position errors, 4 planets: the sun and carrier bearing forces were affected most by sun and carrier errors (the sun's by the sun position error, the carrier's by an error of a pin on the carrier; maximum forces, Fig. 9).",
        position.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>().map(|rs| {
            let sun: Vec<f64> = rs.iter().map(|r| r.metrics.sun.max).collect();
            let car: Vec<f64> = rs.iter().map(|r| r.metrics.carrier.max).collect();
            let mut j = Judge::default();
            for k in 1..4 {
                j.gt(&format!("sun max, sun position vs {} [N]", position[k].label()), scp(rs[0], sun[0]), scp(rs[k], sun[k]));
            }
            let pin = scp(rs[2], car[2]).max(scp(rs[3], car[3]));
            for k in 0..2 {
                j.gt(&format!("carrier max, larger pin error vs {} [N]", position[k].label()), pin, scp(rs[k], car[k]));
            }
            (j, format!("sun max {} N and carrier max {} N under sun / ring / radial / tangential position", list(&sun, 0), list(&car, 0)))
        }),
    );
    c.add(
        "tangential-most-planet",
        "Planet forces and overload sharing are affected most by the planet tangential error (among position errors).",
        position.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>().map(|rs| {
            let overload: Vec<f64> = rs.iter().map(|r| r.metrics.overload_sharing).collect();
            let peak: Vec<f64> = rs.iter().map(|r| peak_planet(r)).collect();
            let mut j = Judge::default();
            for k in 0..3 {
                j.gt(&format!("overload, tangential vs {}", position[k].label()), ls(rs[3], overload[3]), ls(rs[k], overload[k]));
                j.gt(&format!("peak planet force, tangential vs {} [N]", position[k].label()), pp(rs[3], peak[3]), pp(rs[k], peak[k]));
            }
            (j, format!("overload sharing {} and peak planet force {} N for sun / ring / radial / tangential position", list(&overload, 4), list(&peak, 0)))
        }),
    );
    c.add(
        "tangential4-stress",
        "With 4 planets the planet tangential error raises the maximum critical stress most (among position errors) and lowers the minimum critical stress below normal (critical stresses are absolute values, §2).",
        n4.and_then(|n| {
            let rs = position.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>()?;
            let max: Vec<f64> = rs.iter().map(|r| r.metrics.max_critical_stress.abs() * 1e-6).collect();
            let tmin = rs[3].metrics.min_critical_stress.abs() * 1e-6;
            let nmin = n.metrics.min_critical_stress.abs() * 1e-6;
            let mut j = Judge::default();
            for k in 0..3 {
                j.gt(&format!("max critical stress, tangential vs {} [MPa]", position[k].label()), st(max[3]), st(max[k]));
            }
            j.lt("|min critical stress|, tangential vs normal [MPa]", st(tmin), st(nmin));
            Some((
                j,
                format!(
                    "max critical stress {} MPa (sun / ring / radial / tangential; normal {:.1}); |min critical stress| {tmin:.1} MPa vs normal {nmin:.1} MPa",
                    list(&max, 1),
                    n.metrics.max_critical_stress.abs() * 1e-6
                ),
            ))
        }),
    );
    let overload_rise = |planets: usize, n: &CaseResult, kinds: &[ErrorKind]| -> Option<Est> {
        let v: Vec<Est> = kinds
            .iter()
            .filter_map(|&k| s.get(planets, k, E25))
            .map(|r| ls(r, r.metrics.overload_sharing) - ls(n, n.metrics.overload_sharing))
            .collect();
        (v.len() == kinds.len())
            .then(|| v.iter().fold(x(0.0), |a, &y| a + y) * (1.0 / v.len() as f64))
    };
    c.add(
        "four-stronger-than-three",
        "The effects of position errors are stronger with 4 planets (different mesh phasing) than with 3 (same phasing).",
        n4.zip(n3).and_then(|(a, bb)| {
            let (e4, e3) = (overload_rise(4, a, &position)?, overload_rise(3, bb, &position)?);
            let mut j = Judge::default();
            j.gt("mean overload-sharing rise, 4 vs 3 planets", e4, e3);
            Some((j, format!("mean overload-sharing increase over normal of the four position errors at 25 µm: {:.4} (4 planets) vs {:.4} (3 planets)", e4.v, e3.v)))
        }),
    );

    // Runout.
    c.add(
        "sunrunout-higher",
        "Sun runout: forces much higher than normal.",
        n4.zip(s.get(4, SunRunout, E25)).map(|(n, e)| {
            let mut j = Judge::default();
            j.gt(
                "sun mean vs 3 × normal [N]",
                scm(e, e.metrics.sun.mean),
                scm(n, n.metrics.sun.mean) * MUCH,
            );
            j.gt(
                "carrier mean vs 3 × normal [N]",
                scm(e, e.metrics.carrier.mean),
                scm(n, n.metrics.carrier.mean) * MUCH,
            );
            (
                j,
                format!(
                    "sun mean ×{:.2}, carrier mean ×{:.2} of normal (threshold ×3)",
                    e.metrics.sun.mean / n.metrics.sun.mean,
                    e.metrics.carrier.mean / n.metrics.carrier.mean
                ),
            )
        }),
    );
    c.add(
        "sunrunout-planets",
        "Sun runout: planets the same peak and mean, different phases, extra fluctuation at the carrier rotation.",
        n4.zip(s.get(4, SunRunout, E25)).map(|(n, e)| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let r12 = correlation(&averaged(e, 0), &averaged(e, 1));
            let (a, bb) = (averaged_p2p(e, 0), averaged_p2p(n, 0));
            let mut j = Judge::default();
            j.lt("spread of the planet means", spread_of(e, &means, &pm), x(SAME_MEAN));
            j.lt("spread of the planet peaks", spread_of(e, &peaks, &pp), x(SAME_PEAK));
            j.lt("correlation p1–p2 (different phases)", corr(r12), x(IN_PHASE));
            j.gt("planet 1 carrier-rate variation vs 3 × normal [N]", pp(e, a), pp(n, bb) * MUCH);
            (j, format!("means spread {:.2}%, peaks spread {:.2}%; planets 1 and 2 correlation {r12:.2}; carrier-rate variation {a:.0} N vs {bb:.0} N normal", 100.0 * spread(&means), 100.0 * spread(&peaks)))
        }),
    );
    c.add(
        "sunrunout-like-sunpos",
        "Sun runout: magnitudes like those of sun position error.",
        s.get(4, SunRunout, E25)
            .zip(s.get(4, SunPosition, E25))
            .map(|(r, p)| {
                let ratio = scm(r, r.metrics.sun.mean) / scm(p, p.metrics.sun.mean);
                let mut j = Judge::default();
                j.within(
                    "sun mean, sun runout / sun position",
                    ratio,
                    1.0 / ALIKE,
                    ALIKE,
                );
                (
                    j,
                    format!(
                        "sun force mean ×{:.2} of the sun position case (threshold ½–2)",
                        ratio.v
                    ),
                )
            }),
    );
    c.add(
        "sunrunout3-trends",
        "Sun runout, 3 planets: the same trends as with 4 (sun and carrier forces much higher than normal; planets the same peak and mean).",
        n3.zip(s.get(3, SunRunout, E25)).map(|(n, e)| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.gt("sun mean vs 3 × normal [N]", scm(e, e.metrics.sun.mean), scm(n, n.metrics.sun.mean) * MUCH);
            j.gt("carrier mean vs 3 × normal [N]", scm(e, e.metrics.carrier.mean), scm(n, n.metrics.carrier.mean) * MUCH);
            j.lt("spread of the planet means", spread_of(e, &means, &pm), x(SAME_MEAN));
            j.lt("spread of the planet peaks", spread_of(e, &peaks, &pp), x(SAME_PEAK));
            (j, format!("sun mean {:.0} vs {:.0} N, carrier mean {:.0} vs {:.0} N normal; planet means spread {:.2}%, peaks spread {:.2}%", e.metrics.sun.mean, n.metrics.sun.mean, e.metrics.carrier.mean, n.metrics.carrier.mean, 100.0 * spread(&means), 100.0 * spread(&peaks)))
        }),
    );
    c.add(
        "ringrunout-like-sunrunout",
        "Ring runout about the same as sun runout.",
        s.get(4, RingRunout, E25)
            .zip(s.get(4, SunRunout, E25))
            .map(|(r, sr)| {
                let a = scm(r, r.metrics.sun.mean) / scm(sr, sr.metrics.sun.mean);
                let bb = scm(r, r.metrics.carrier.mean) / scm(sr, sr.metrics.carrier.mean);
                let mut j = Judge::default();
                j.within("sun mean, ring / sun runout", a, 1.0 / ALIKE, ALIKE);
                j.within("carrier mean, ring / sun runout", bb, 1.0 / ALIKE, ALIKE);
                (
                    j,
                    format!(
                        "ring/sun runout: sun mean ×{:.2}, carrier mean ×{:.2} (threshold ½–2)",
                        a.v, bb.v
                    ),
                )
            }),
    );
    c.add(
        "planetrunout-zero",
        "Planet runout: the sun and carrier forces decrease to zero at the moments when all planets carry the same load.",
        s.get(4, PlanetRunout, E25).map(|e| {
            let m = &e.metrics;
            let mut j = Judge::default();
            j.lt("sun min vs 15% of its max [N]", scp(e, m.sun.min), scp(e, m.sun.max) * FALLS_TO_ZERO);
            j.lt("carrier min vs 15% of its max [N]", scp(e, m.carrier.min), scp(e, m.carrier.max) * FALLS_TO_ZERO);
            (j, format!("sun force min/max {:.0}/{:.0} N, carrier {:.0}/{:.0} N (to zero: min below 15% of max)", m.sun.min, m.sun.max, m.carrier.min, m.carrier.max))
        }),
    );
    c.add(
        "planetrunout-sun-carrier",
        "Planet runout: the peak-to-peak of the sun and carrier forces becomes much larger than under other conditions (raw peak-to-peak, 4 planets, every other error at 25 µm).",
        s.get(4, PlanetRunout, E25).map(|e| {
            let others: Vec<&CaseResult> = ErrorKind::ERRORS.iter().filter(|&&k| k != PlanetRunout).filter_map(|&k| s.get(4, k, E25)).collect();
            let mut j = Judge::default();
            for (body, f) in [("sun", (|r: &CaseResult| r.metrics.sun.peak_to_peak) as fn(&CaseResult) -> f64), ("carrier", |r: &CaseResult| r.metrics.carrier.peak_to_peak)] {
                let top = others.iter().fold(x(0.0), |a, r| a.max(scp(r, f(r))));
                j.gt(&format!("{body} p-p vs 3 × the largest of the other errors [N]"), scp(e, f(e)), top * MUCH);
            }
            let sun: Vec<f64> = others.iter().map(|r| r.metrics.sun.peak_to_peak).collect();
            let car: Vec<f64> = others.iter().map(|r| r.metrics.carrier.peak_to_peak).collect();
            (j, format!("planet runout: sun p-p {:.0} N, carrier p-p {:.0} N; other errors (paper order, without planet runout): sun {} N, carrier {} N (much larger: ×3)", e.metrics.sun.peak_to_peak, e.metrics.carrier.peak_to_peak, list(&sun, 0), list(&car, 0)))
        }),
    );
    c.add(
        "planetrunout-planets",
        "Planet runout: planets the same mean, different peak-to-peak.",
        s.get(4, PlanetRunout, E25).map(|e| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let p2p: Vec<f64> = e.metrics.planets.iter().map(|p| p.peak_to_peak).collect();
            let mut j = Judge::default();
            j.lt("spread of the planet means", spread_of(e, &means, &pm), x(SAME_MEAN));
            j.gt("spread of the planet p-p (different)", spread_of(e, &p2p, &pp), x(SAME_PEAK));
            (j, format!("means spread {:.2}% (threshold 1%); peak-to-peak {} N, spread {:.1}% (different: > 5%)", 100.0 * spread(&means), list(&p2p, 0), 100.0 * spread(&p2p)))
        }),
    );
    c.add(
        "planetrunout4-phases",
        "Planet runout, 4 planets: p1 and p3 in phase, p2 and p4 in phase; p1 the largest peak.",
        s.get(4, PlanetRunout, E25).map(|e| {
            let c13 = correlation(&averaged(e, 0), &averaged(e, 2));
            let c24 = correlation(&averaged(e, 1), &averaged(e, 3));
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.gt("correlation p1–p3", corr(c13), x(IN_PHASE));
            j.gt("correlation p2–p4", corr(c24), x(IN_PHASE));
            for (i, &p) in peaks.iter().enumerate().skip(1) {
                j.gt(
                    &format!("peak p1 vs p{} [N]", i + 1),
                    pp(e, peaks[0]),
                    pp(e, p),
                );
            }
            (
                j,
                format!(
                    "correlation p1–p3 {c13:.2}, p2–p4 {c24:.2} (threshold 0.8); peaks {} N",
                    list(&peaks, 0)
                ),
            )
        }),
    );
    c.add(
        "planetrunout3-phases",
        "Planet runout, 3 planets: p2 and p3 in phase; p1 the largest peak.",
        s.get(3, PlanetRunout, E25).map(|e| {
            let c23 = correlation(&averaged(e, 1), &averaged(e, 2));
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.gt("correlation p2–p3", corr(c23), x(IN_PHASE));
            for (i, &p) in peaks.iter().enumerate().skip(1) {
                j.gt(
                    &format!("peak p1 vs p{} [N]", i + 1),
                    pp(e, peaks[0]),
                    pp(e, p),
                );
            }
            (
                j,
                format!(
                    "correlation p2–p3 {c23:.2} (threshold 0.8); peaks {} N",
                    list(&peaks, 0)
                ),
            )
        }),
    );
    c.add(
        "runout-proportional",
        "Runout raises sun and carrier forces in proportion to its size (4 planets).",
        n4.and_then(|n| {
            let mut j = Judge::default();
            let mut evidence = Vec::new();
            for kind in runouts {
                let (a, bb) = (s.get(4, kind, E25)?, s.get(4, kind, E50)?);
                for (body, carrier) in [("sun", false), ("carrier", true)] {
                    let ratio = added(bb, n, added_force_rms(bb, n, carrier)) / added(a, n, added_force_rms(a, n, carrier));
                    j.within(&format!("{} {body}, 50 / 25 µm", kind.label()), ratio, PROPORTION.0, PROPORTION.1);
                    evidence.push(format!("{} {body} ×{:.2}", kind.label(), ratio.v));
                }
            }
            Some((j, format!("force added by the error (rms of the vector difference from normal), 50 µm / 25 µm: {} (threshold 1.6–2.4)", evidence.join("; "))))
        }),
    );
    c.add(
        "runout3-from-zero",
        "Runout, 3 planets: the sun and carrier forces, zero in normal conditions, rise when any gear has a runout error.",
        n3.and_then(|n| {
            let p = planet_mean_force(n);
            let mut j = Judge::default();
            j.lt("normal sun mean vs 1% of a planet's [N]", scm(n, n.metrics.sun.mean), pm(n, p) * ZERO);
            j.lt("normal carrier mean vs 1% of a planet's [N]", scm(n, n.metrics.carrier.mean), pm(n, p) * ZERO);
            let mut ev = Vec::new();
            for kind in runouts {
                let e = s.get(3, kind, E25)?;
                j.gt(&format!("{} sun mean vs 1% of a planet's [N]", kind.label()), scm(e, e.metrics.sun.mean), pm(n, p) * ZERO);
                j.gt(&format!("{} carrier mean vs 1% of a planet's [N]", kind.label()), scm(e, e.metrics.carrier.mean), pm(n, p) * ZERO);
                ev.push(format!("{} {:.0} / {:.0} N", kind.label(), e.metrics.sun.mean, e.metrics.carrier.mean));
            }
            Some((j, format!("sun / carrier mean: normal {:.2} / {:.2} N; {} (zero: below 1% of {p:.0} N)", n.metrics.sun.mean, n.metrics.carrier.mean, ev.join(", "))))
        }),
    );
    c.add(
        "runout4-own-gear",
        "With 4 planets each bearing force is most affected by the runout of its own gear (maximum forces, Fig. 14).",
        runouts.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>().map(|rs| {
            let sun: Vec<f64> = rs.iter().map(|r| r.metrics.sun.max).collect();
            let p1: Vec<f64> = rs.iter().map(|r| r.metrics.planets[0].max).collect();
            let mut j = Judge::default();
            for k in 1..3 {
                j.gt(&format!("sun max, sun runout vs {} [N]", runouts[k].label()), scp(rs[0], sun[0]), scp(rs[k], sun[k]));
            }
            for k in 0..2 {
                j.gt(&format!("planet 1 max, planet runout vs {} [N]", runouts[k].label()), pp(rs[2], p1[2]), pp(rs[k], p1[k]));
            }
            let sp: Vec<f64> = rs.iter().map(|r| r.metrics.sun.peak_to_peak).collect();
            (j, format!("sun bearing max {} N (p-p {} N) and planet 1 bearing max {} N under sun / ring / planet runout", list(&sun, 0), list(&sp, 0), list(&p1, 0)))
        }),
    );
    c.add(
        "runout3-planet-greatest",
        "With 3 planets the effects of planet runout are always the greatest (among runouts; on every bearing's maximum force, Fig. 15).",
        runouts.iter().map(|&k| s.get(3, k, E25)).collect::<Option<Vec<_>>>().map(|rs| {
            let sun: Vec<f64> = rs.iter().map(|r| r.metrics.sun.max).collect();
            let car: Vec<f64> = rs.iter().map(|r| r.metrics.carrier.max).collect();
            let peak: Vec<f64> = rs.iter().map(|r| peak_planet(r)).collect();
            let mut j = Judge::default();
            for k in 0..2 {
                j.gt(&format!("sun max, planet runout vs {} [N]", runouts[k].label()), scp(rs[2], sun[2]), scp(rs[k], sun[k]));
                j.gt(&format!("carrier max, planet runout vs {} [N]", runouts[k].label()), scp(rs[2], car[2]), scp(rs[k], car[k]));
                j.gt(&format!("peak planet force, planet runout vs {} [N]", runouts[k].label()), pp(rs[2], peak[2]), pp(rs[k], peak[k]));
            }
            (j, format!("sun max {} N, carrier max {} N, peak planet force {} N under sun / ring / planet runout", list(&sun, 0), list(&car, 0), list(&peak, 0)))
        }),
    );

    // Thickness.
    let between = |kind: ErrorKind| -> Option<(Judge, String)> {
        let (n, t) = (n4?, s.get(4, kind, E25)?);
        let others = strong
            .iter()
            .map(|&k| s.get(4, k, E25))
            .collect::<Option<Vec<_>>>()?;
        let mut j = Judge::default();
        let mut ev = Vec::new();
        for (body, f) in [
            (
                "sun",
                (|r: &CaseResult| r.metrics.sun.mean) as fn(&CaseResult) -> f64,
            ),
            ("carrier", |r: &CaseResult| r.metrics.carrier.mean),
        ] {
            j.gt(
                &format!("{body} mean vs normal [N]"),
                scm(t, f(t)),
                scm(n, f(n)),
            );
            let low = others.iter().fold(x(f64::MAX), |a, r| a.min(scm(r, f(r))));
            j.lt(
                &format!("{body} mean vs the smallest of the position and runout errors [N]"),
                scm(t, f(t)),
                low,
            );
            ev.push(format!(
                "{body} mean {:.0} N: normal {:.0}, position and runout errors {} N",
                f(t),
                f(n),
                list(&others.iter().map(|r| f(r)).collect::<Vec<_>>(), 0)
            ));
        }
        Some((
            j,
            format!(
                "{} (sun / ring position, planet tangential, sun / ring / planet runout)",
                ev.join("; ")
            ),
        ))
    };
    c.add(
        "sunthick-between",
        "Sun thickness error: bearing forces above normal but below those of the position and runout errors.",
        between(SunThickness),
    );
    c.add(
        "sunthick-rise-new-planet",
        "Sun thickness error: whenever the sun's erroneous teeth begin to mesh with a new planet, the sun and carrier forces increase rapidly (mesh-averaged force over the 2 mesh cycles after the run's leading tooth enters a planet's mesh against the 2 before, 4 planets).",
        s.get(4, SunThickness, E25).map(|e| {
            let (sun, car) = (
                mesh_average(&e.series.sun, e.series.dt, e.series.mesh_frequency),
                mesh_average(&e.series.carrier, e.series.dt, e.series.mesh_frequency),
            );
            // One tooth pitch of the sun against the carrier is one mesh cycle.
            let w = ((2.0 / e.series.mesh_frequency / e.series.dt).round() as usize).max(1);
            let entry = sun_run_teeth(e) - 0.5;
            let len = e.series.time.len();
            let mut j = Judge::default();
            let mut rises = (Vec::new(), Vec::new());
            for k in w..len.saturating_sub(w) {
                for i in 0..e.series.planet_angles.len() {
                    let (d0, d1) = (run_offset(e, k - 1, i), run_offset(e, k, i));
                    if !(d0 >= entry && d1 < entry) {
                        continue;
                    }
                    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
                    let (sa, sb) = (mean(&sun[k..k + w]), mean(&sun[k - w..k]));
                    let (ca, cb) = (mean(&car[k..k + w]), mean(&car[k - w..k]));
                    j.gt(&format!("sun, entry at planet {} t = {:.4} s [N]", i + 1, e.series.time[k]), scm(e, sa), scm(e, sb));
                    j.gt(&format!("carrier, entry at planet {} t = {:.4} s [N]", i + 1, e.series.time[k]), scm(e, ca), scm(e, cb));
                    rises.0.push(sa - sb);
                    rises.1.push(ca - cb);
                }
            }
            if rises.0.is_empty() {
                j.push(Verdict::Undecided, "no entry of the run into a planet's mesh inside the record".into());
            }
            (j, format!("rise of the mesh-averaged sun force at each entry {} N, of the carrier force {} N", list(&rises.0, 0), list(&rises.1, 0)))
        }),
    );
    c.add(
        "sunthick4-planets-same",
        "Sun thickness error, 4 planets: the planet bearings have almost the same mean and peak values.",
        s.get(4, SunThickness, E25).map(|e| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.lt("spread of the planet means", spread_of(e, &means, &pm), x(SAME_MEAN));
            j.lt("spread of the planet peaks", spread_of(e, &peaks, &pp), x(SAME_PEAK));
            (j, format!("means {} N spread {:.2}%; peaks {} N spread {:.2}%", list(&means, 0), 100.0 * spread(&means), list(&peaks, 0), 100.0 * spread(&peaks)))
        }),
    );
    c.add(
        "sunthick4-symmetric-phases",
        "Sun thickness error, 4 planets: the planets at symmetric positions have the same phases (p1 and p3, p2 and p4).",
        s.get(4, SunThickness, E25).map(|e| {
            let c13 = correlation(&averaged(e, 0), &averaged(e, 2));
            let c24 = correlation(&averaged(e, 1), &averaged(e, 3));
            let mut j = Judge::default();
            j.gt("correlation p1–p3", corr(c13), x(IN_PHASE));
            j.gt("correlation p2–p4", corr(c24), x(IN_PHASE));
            (j, format!("correlation of the mesh-averaged forces p1–p3 {c13:.2}, p2–p4 {c24:.2} (threshold 0.8)"))
        }),
    );
    c.add(
        "sunthick-max-ls",
        "Sun thickness error: when a planet meshes with the erroneous teeth it has the maximum load sharing (steps where one planet alone meshes with them, a pitch clear of the run's ends; mesh-averaged LS, 4 planets).",
        s.get(4, SunThickness, E25).map(|e| {
            let n = e.series.planet_angles.len();
            let lsa: Vec<Vec<f64>> = (0..n).map(|i| mesh_average(&e.series.load_sharing[i], e.series.dt, e.series.mesh_frequency)).collect();
            let run = sun_run_teeth(e);
            let z = e.series.sun_teeth as f64;
            let mut j = Judge::default();
            let steps: Vec<Verdict> = (0..e.series.time.len())
                .filter_map(|k| {
                    let d: Vec<f64> = (0..n).map(|i| run_offset(e, k, i)).collect();
                    let inside: Vec<usize> = (0..n).filter(|&i| (1.0..=run - 2.0).contains(&d[i])).collect();
                    let clear = (0..n).filter(|&i| d[i] > run + 0.5 && d[i] < z - 1.5).count();
                    (inside.len() == 1 && clear == n - 1).then(|| {
                        let p = inside[0];
                        (0..n).filter(|&i| i != p).fold(Verdict::Held, |v, i| v.and(lsm(e, lsa[p][k]).gt(lsm(e, lsa[i][k]))))
                    })
                })
                .collect();
            always(&mut j, "the planet meshing with the erroneous teeth has the highest LS", steps.into_iter());
            let peaks: Vec<f64> = e.metrics.load_sharing.iter().map(|l| 100.0 * l.max).collect();
            (j, format!("peak LS {} %", list(&peaks, 2)))
        }),
    );
    c.add(
        "sunthick3-phases",
        "Sun thickness error, 3 planets: the planet bearings have almost the same mean and peak values, and all planets have different phases.",
        s.get(3, SunThickness, E25).map(|e| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.lt("spread of the planet means", spread_of(e, &means, &pm), x(SAME_MEAN));
            j.lt("spread of the planet peaks", spread_of(e, &peaks, &pp), x(SAME_PEAK));
            let mut cs = Vec::new();
            for (a, bb) in [(0, 1), (0, 2), (1, 2)] {
                let r = correlation(&averaged(e, a), &averaged(e, bb));
                cs.push(format!("p{}–p{} {r:.2}", a + 1, bb + 1));
                j.lt(&format!("correlation p{}–p{} (different phases)", a + 1, bb + 1), corr(r), x(IN_PHASE));
            }
            (j, format!("means spread {:.2}%, peaks spread {:.2}%; correlation of the mesh-averaged forces {}", 100.0 * spread(&means), 100.0 * spread(&peaks), cs.join(", ")))
        }),
    );
    c.add(
        "ringthick-like-sunthick",
        "Ring thickness error about the same as sun thickness error.",
        s.get(4, RingThickness, E25).zip(s.get(4, SunThickness, E25)).zip(n4).map(|((r, t), n)| {
            let inc = |y: &CaseResult| scm(y, y.metrics.carrier.mean) - scm(n, n.metrics.carrier.mean);
            let ratio = inc(r) / inc(t);
            let mut j = Judge::default();
            j.within("carrier increment over normal, ring / sun thickness", ratio, 1.0 / ALIKE, ALIKE);
            (j, format!("carrier force increment over normal: ring thickness ×{:.2} of sun thickness (threshold ½–2)", ratio.v))
        }),
    );
    c.add(
        "planetthick-between",
        "Planet thickness error: bearing forces above normal but below those of the position and runout errors.",
        between(PlanetThickness),
    );
    c.add(
        "planetthick4-order",
        "Planet thickness error, 4 planets: p1 highest, p3 second, p2 and p4 lowest with the same mean and peak.",
        s.get(4, PlanetThickness, E25).map(|e| {
            let m: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let pk: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.gt("mean p1 vs p3 [N]", pm(e, m[0]), pm(e, m[2]));
            j.gt("mean p3 vs p2 [N]", pm(e, m[2]), pm(e, m[1]));
            j.gt("mean p3 vs p4 [N]", pm(e, m[2]), pm(e, m[3]));
            j.lt("spread of the means of p2 and p4", spread_of(e, &[m[1], m[3]], &pm), x(SAME_MEAN));
            j.lt("spread of the peaks of p2 and p4", spread_of(e, &[pk[1], pk[3]], &pp), x(SAME_PEAK));
            (j, format!("means {} N; peaks {} N", list(&m, 0), list(&pk, 0)))
        }),
    );
    c.add(
        "planetthick3",
        "Planet thickness error, 3 planets: p2 and p3 the same mean, peak and phase.",
        s.get(3, PlanetThickness, E25).map(|e| {
            let (a, bb) = (&e.metrics.planets[1], &e.metrics.planets[2]);
            let r = correlation(&e.series.planets[1], &e.series.planets[2]);
            let mut j = Judge::default();
            j.lt(
                "spread of the means of p2 and p3",
                spread_of(e, &[a.mean, bb.mean], &pm),
                x(SAME_MEAN),
            );
            j.lt(
                "spread of the peaks of p2 and p3",
                spread_of(e, &[a.max, bb.max], &pp),
                x(SAME_PEAK),
            );
            j.gt("correlation p2–p3", corr(r), x(IN_PHASE));
            (
                j,
                format!(
                    "p2 / p3 mean {:.0} / {:.0} N, peak {:.0} / {:.0} N, correlation {r:.3}",
                    a.mean, bb.mean, a.max, bb.max
                ),
            )
        }),
    );
    c.add(
        "thickness-own-gear",
        "Thickness errors: the bearing forces are most affected by an error in each related bearing's gear (maximum forces, Figs 18–19: the sun's by the sun thickness error, planet 1's by its own; 4 and 3 planets).",
        {
            let mut j = Judge::default();
            let mut ev = Vec::new();
            for planets in [4, 3] {
                if let Some(rs) = thicknesses.iter().map(|&k| s.get(planets, k, E25)).collect::<Option<Vec<_>>>() {
                    let sun: Vec<f64> = rs.iter().map(|r| r.metrics.sun.max).collect();
                    let p1: Vec<f64> = rs.iter().map(|r| r.metrics.planets[0].max).collect();
                    for k in 1..3 {
                        j.gt(&format!("{planets}p sun max, sun thickness vs {} [N]", thicknesses[k].label()), scp(rs[0], sun[0]), scp(rs[k], sun[k]));
                    }
                    for k in 0..2 {
                        j.gt(&format!("{planets}p planet 1 max, planet thickness vs {} [N]", thicknesses[k].label()), pp(rs[2], p1[2]), pp(rs[k], p1[k]));
                    }
                    ev.push(format!("{planets} planets: sun max {} N, planet 1 max {} N", list(&sun, 0), list(&p1, 0)));
                }
            }
            (!ev.is_empty()).then(|| (j, format!("{} under sun / ring / planet thickness", ev.join("; "))))
        },
    );

    // Overall (§4).
    c.add(
        "thickness-least",
        "Overall: thickness errors affect bearing forces least.",
        n4.and_then(|n| {
            let inc = |k: ErrorKind| s.get(4, k, E25).map(|r| scm(r, r.metrics.sun.mean) - scm(n, n.metrics.sun.mean) + scm(r, r.metrics.carrier.mean) - scm(n, n.metrics.carrier.mean));
            let thick = thicknesses.iter().map(|&k| inc(k)).collect::<Option<Vec<_>>>()?;
            let other = strong.iter().map(|&k| inc(k)).collect::<Option<Vec<_>>>()?;
            let tmax = thick.iter().copied().fold(x(f64::MIN), Est::max);
            let omin = other.iter().copied().fold(x(f64::MAX), Est::min);
            let mut j = Judge::default();
            j.lt("largest thickness increment vs smallest position / runout increment [N]", tmax, omin);
            Some((j, format!("sun + carrier mean increment over normal: thickness errors {} N; position (but radial) and runout errors {} N", list(&thick.iter().map(|e| e.v).collect::<Vec<_>>(), 0), list(&other.iter().map(|e| e.v).collect::<Vec<_>>(), 0))))
        }),
    );
    c.add(
        "own-gear-overall",
        "Overall: each bearing force is most affected by errors in the gear its bearing supports (4 planets, 25 µm, maximum forces: the sun's by a sun error, planet 1's by a planet 1 error).",
        ErrorKind::ERRORS.iter().map(|&k| s.get(4, k, E25).map(|r| (k, r))).collect::<Option<Vec<_>>>().map(|rs| {
            let sun_own = |k: ErrorKind| matches!(k, SunPosition | SunRunout | SunThickness);
            let top = |own: &dyn Fn(ErrorKind) -> bool, f: &dyn Fn(&CaseResult) -> Est, yes: bool| {
                rs.iter().filter(|(k, _)| own(*k) == yes).fold(x(f64::MIN), |a, (_, r)| a.max(f(r)))
            };
            let sun = |r: &CaseResult| scp(r, r.metrics.sun.max);
            let p1 = |r: &CaseResult| pp(r, r.metrics.planets[0].max);
            let planet_own = |k: ErrorKind| k.on_planet();
            let mut j = Judge::default();
            j.gt("sun max: largest under a sun error vs under any other [N]", top(&sun_own, &sun, true), top(&sun_own, &sun, false));
            j.gt("planet 1 max: largest under a planet 1 error vs under any other [N]", top(&planet_own, &p1, true), top(&planet_own, &p1, false));
            (
                j,
                format!(
                    "sun max {} N; planet 1 max {} N (paper order: sun / ring position, radial, tangential, sun / ring / planet runout, sun / ring / planet thickness)",
                    list(&rs.iter().map(|(_, r)| r.metrics.sun.max).collect::<Vec<_>>(), 0),
                    list(&rs.iter().map(|(_, r)| r.metrics.planets[0].max).collect::<Vec<_>>(), 0)
                ),
            )
        }),
    );
    c.add(
        "planet-errors-hinder-ls",
        "Overall: planet-related errors hinder equal load sharing most.",
        {
            let rs: Vec<&CaseResult> = ErrorKind::ERRORS
                .iter()
                .filter_map(|&k| s.get(4, k, E25))
                .collect();
            (rs.len() == ErrorKind::ERRORS.len()).then(|| {
                let top = |planet: bool| {
                    rs.iter()
                        .filter(|r| r.case.kind.on_planet() == planet)
                        .fold(x(f64::MIN), |a, r| a.max(ls(r, r.metrics.overload_sharing)))
                };
                let mut j = Judge::default();
                j.gt(
                    "largest overload sharing: planet errors vs the others",
                    top(true),
                    top(false),
                );
                let best = rs.iter().fold(rs[0], |bb, r| {
                    if r.metrics.overload_sharing > bb.metrics.overload_sharing {
                        r
                    } else {
                        bb
                    }
                });
                (
                    j,
                    format!(
                        "largest overload sharing {:.4} ({}); of the sun and ring errors {:.4}",
                        best.metrics.overload_sharing,
                        best.case.name(),
                        top(false).v
                    ),
                )
            })
        },
    );
    c.add(
        "errors-stronger-with-four",
        "Overall: the effects of errors are more dominant for the different mesh phasing system (4 planets) than for the same mesh phasing system (3) (mean overload-sharing rise over all errors at 25 µm).",
        n4.zip(n3).and_then(|(a, bb)| {
            let (e4, e3) = (overload_rise(4, a, &ErrorKind::ERRORS)?, overload_rise(3, bb, &ErrorKind::ERRORS)?);
            let mut j = Judge::default();
            j.gt("mean overload-sharing rise, 4 vs 3 planets", e4, e3);
            Some((j, format!("mean overload-sharing increase over normal of the ten errors at 25 µm: {:.4} (4 planets) vs {:.4} (3 planets)", e4.v, e3.v)))
        }),
    );
    c.add(
        "planets-much-greater",
        "Overall: the planet bearing forces are much greater than the sun and carrier bearing forces (every case).",
        (!s.results.is_empty()).then(|| {
            let mut j = Judge::default();
            let mut worst = (f64::MAX, String::new());
            for r in &s.results {
                let p = r.metrics.planets.iter().map(|p| p.mean).fold(f64::MAX, f64::min);
                let other = r.metrics.sun.max.max(r.metrics.carrier.max);
                j.gt(&format!("{}: smallest planet mean vs 3 × larger sun / carrier peak [N]", r.case.name()), pm(r, p), scp(r, other) * MUCH);
                if p / other < worst.0 {
                    worst = (p / other, format!("{}: smallest planet mean {p:.0} N, sun / carrier peak {:.0} / {:.0} N", r.case.name(), r.metrics.sun.max, r.metrics.carrier.max));
                }
            }
            (j, format!("least ratio ×{:.1} in {} (much greater: ×3)", worst.0, worst.1))
        }),
    );
    c.add(
        "planet-forces-planet-errors",
        "Overall: the planet bearing forces are the most sensitive to errors in the planet gear (largest planet force, 4 planets, 25 µm).",
        {
            let rs: Vec<&CaseResult> = ErrorKind::ERRORS.iter().filter_map(|&k| s.get(4, k, E25)).collect();
            (rs.len() == ErrorKind::ERRORS.len()).then(|| {
                let top = |planet: bool| rs.iter().filter(|r| r.case.kind.on_planet() == planet).fold(x(f64::MIN), |a, r| a.max(pp(r, peak_planet(r))));
                let mut j = Judge::default();
                j.gt("peak planet force: planet errors vs the others [N]", top(true), top(false));
                (j, format!("peak planet force {} N (paper order)", list(&rs.iter().map(|r| peak_planet(r)).collect::<Vec<_>>(), 0)))
            })
        },
    );
    c.add(
        "tangential-runout-critical",
        "Abstract: the carrier indexing error (planet tangential position) and planet runout are the most critical factors for the planet bearing force, load sharing and critical stress (the two largest of each among the errors, 4 planets, 25 µm).",
        {
            let rs: Vec<&CaseResult> = ErrorKind::ERRORS.iter().filter_map(|&k| s.get(4, k, E25)).collect();
            (rs.len() == ErrorKind::ERRORS.len()).then(|| {
                let key = |k: ErrorKind| matches!(k, PlanetTangential | PlanetRunout);
                let mut j = Judge::default();
                let mut ev = Vec::new();
                for (what, f) in [
                    ("peak planet force [N]", (&|r: &CaseResult| pp(r, peak_planet(r))) as &dyn Fn(&CaseResult) -> Est),
                    ("overload sharing", &|r: &CaseResult| ls(r, r.metrics.overload_sharing)),
                    ("max critical stress [MPa]", &|r: &CaseResult| st(r.metrics.max_critical_stress.abs() * 1e-6)),
                ] {
                    let low = rs.iter().filter(|r| key(r.case.kind)).fold(x(f64::MAX), |a, r| a.min(f(r)));
                    let high = rs.iter().filter(|r| !key(r.case.kind)).fold(x(f64::MIN), |a, r| a.max(f(r)));
                    j.gt(&format!("{what}: smaller of tangential and planet runout vs largest other"), low, high);
                    ev.push(format!("{what} {}", list(&rs.iter().map(|r| f(r).v).collect::<Vec<_>>(), 4)));
                }
                (j, format!("{} (paper order)", ev.join("; ")))
            })
        },
    );
    c.add(
        "several-fold",
        "Overall: errors can raise sun and carrier bearing forces several fold.",
        n4.map(|n| {
            let mut v = Verdict::Failed;
            let mut best = (0.0, String::new());
            for r in s.results.iter().filter(|r| r.case.planets == 4 && r.case.kind != Normal) {
                let rs = scm(r, r.metrics.sun.mean) / scm(n, n.metrics.sun.mean);
                let rc = scm(r, r.metrics.carrier.mean) / scm(n, n.metrics.carrier.mean);
                v = v.or(rs.gt(x(MUCH)).and(rc.gt(x(MUCH))));
                let m = rs.min(rc);
                if m.v > best.0 {
                    best = (m.v, format!("{}: sun ×{} carrier ×{}", r.case.name(), rs.show(), rc.show()));
                }
            }
            let mut j = Judge::default();
            j.push(v, format!("some error raises both the sun and the carrier mean above ×3 of normal {}; the largest joint rise is in {}", v.mark(), best.1));
            (j, format!("largest joint rise of the sun and carrier mean forces over normal: ×{:.1} ({}; threshold ×3)", best.0, best.1))
        }),
    );
    c.add(
        "radial-little-effect",
        "Overall: planet radial position error has little effect.",
        n4.zip(s.get(4, PlanetRadial, E25)).zip(s.get(4, PlanetTangential, E25)).map(|((n, r), t)| {
            let shift = |y: &CaseResult| (lsm(y, y.metrics.load_sharing[0].mean) - lsm(n, n.metrics.load_sharing[0].mean)).abs();
            let mut j = Judge::default();
            j.lt("|planet 1 mean LS shift|, radial vs a fifth of tangential", shift(r), shift(t) * 0.2);
            (j, format!("planet 1 mean LS shift {:+.3}% (radial) vs {:+.3}% (tangential), threshold a fifth", 100.0 * (r.metrics.load_sharing[0].mean - n.metrics.load_sharing[0].mean), 100.0 * (t.metrics.load_sharing[0].mean - n.metrics.load_sharing[0].mean)))
        }),
    );
    c.out
}

/// Planet forces at step k averaged over one mesh period around it.
fn mesh_average_at(series: &[Vec<f64>], r: &CaseResult, k: usize) -> Vec<f64> {
    let w = ((1.0 / r.series.mesh_frequency / r.series.dt).round() as usize).max(1);
    let (a, b) = (
        k.saturating_sub(w / 2),
        (k + w - w / 2).min(series[0].len()),
    );
    series
        .iter()
        .map(|v| v[a..b].iter().sum::<f64>() / (b - a) as f64)
        .collect()
}

#[cfg(test)]
mod tests {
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

    #[test]
    fn every_finding_id_is_unique() {
        let mut ids = IDS.to_vec();
        ids.sort_unstable();
        let n = ids.len();
        ids.dedup();
        assert_eq!(ids.len(), n, "a finding id is used twice");
    }
}
